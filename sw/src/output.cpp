// SPDX-License-Identifier: MIT
// All-or-nothing output files.
#include "sm/sw/output.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

namespace sm::io {

namespace fs = std::filesystem;

OutputTransaction::~OutputTransaction() { rollback(); }

std::string OutputTransaction::temp_name(const std::string& path) {
  const fs::path target(path);
  return (target.parent_path() / ("." + target.filename().string() + ".part")).string();
}

void OutputTransaction::check_target(const std::string& path) {
  const fs::path target(path);
  if (path.empty() || target.filename().empty() || target.filename() == "." ||
      target.filename() == "..") {
    throw std::invalid_argument("output = '" + path + "' is not a file name");
  }
  if (fs::is_directory(target)) {
    throw std::invalid_argument("output = '" + path + "' is a directory (give a file name)");
  }
}

std::string OutputTransaction::prepare(const std::string& path) {
  if (done_) throw std::logic_error("output transaction already committed");
  check_target(path);
  const fs::path target(path);
  if (std::find(targets_.begin(), targets_.end(), path) != targets_.end()) {
    throw std::invalid_argument("output = '" + path + "' is written twice by this command");
  }
  // Create the missing parent directories, remembering them (outermost first) for rollback().
  std::vector<fs::path> missing;
  for (fs::path p = target.parent_path(); !p.empty() && !fs::exists(p); p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    std::error_code ec;
    if (!fs::create_directory(*it, ec) && ec) {
      throw std::runtime_error("cannot create directory '" + it->string() + "' for '" + path +
                               "': " + ec.message());
    }
    made_dirs_.push_back(it->string());
  }
  if (!target.parent_path().empty() && !fs::is_directory(target.parent_path())) {
    throw std::invalid_argument("output = '" + path + "': '" + target.parent_path().string() +
                                "' is not a directory");
  }
  const std::string tmp = temp_name(path);
  targets_.push_back(path);
  temps_.push_back(tmp);
  return tmp;
}

void OutputTransaction::add(const std::string& path, const std::string& bytes) {
  const std::string tmp = prepare(path);
  std::ofstream os(tmp, std::ios::binary);
  os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  os.close();
  if (!os) throw std::runtime_error("cannot write '" + path + "' (temporary '" + tmp + "')");
}

void OutputTransaction::add_png(const std::string& path, const cv::Mat& img) {
  std::vector<unsigned char> buf;
  if (img.empty() || !cv::imencode(".png", img, buf)) {
    throw std::runtime_error("cannot encode '" + path + "' as PNG");
  }
  add(path, std::string(buf.begin(), buf.end()));
}

std::string OutputTransaction::reserve(const std::string& path) {
  const std::string tmp = prepare(path);
  std::ofstream os(tmp, std::ios::binary);
  if (!os) throw std::invalid_argument("output = '" + path + "' cannot be created");
  return tmp;
}

void OutputTransaction::commit() {
  for (std::size_t i = 0; i < temps_.size(); ++i) {
    std::error_code ec;
    fs::rename(temps_[i], targets_[i], ec);
    if (ec) {
      throw std::runtime_error("cannot rename '" + temps_[i] + "' to '" + targets_[i] +
                               "': " + ec.message() + " (" + std::to_string(i) + " of " +
                               std::to_string(temps_.size()) + " files committed)");
    }
  }
  done_ = true;
}

void OutputTransaction::rollback() {
  if (done_) return;
  std::error_code ec;
  for (const auto& t : temps_) fs::remove(t, ec);
  for (auto it = made_dirs_.rbegin(); it != made_dirs_.rend(); ++it) fs::remove(*it, ec);
  temps_.clear();
  targets_.clear();
  made_dirs_.clear();
}

}  // namespace sm::io
