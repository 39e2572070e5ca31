// SPDX-License-Identifier: MIT
// Output transactions: nothing under a final name before commit, hidden temporaries that no
// extension glob matches, and a failed command leaves neither temporaries nor new directories.
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "sm/sw/output.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / (tag + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Every file name under dir, recursively.
std::vector<std::string> names_under(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.push_back(e.path().filename());
  return out;
}

}  // namespace

TEST_CASE("temporaries are hidden and do not end in the final extension", "[output][sw]") {
  CHECK(sm::io::OutputTransaction::temp_name("out/run_report.json") == "out/.run_report.json.part");
  CHECK(sm::io::OutputTransaction::temp_name("a.png") == ".a.png.part");
  const fs::path dir = fresh("sm_out_tmp_");
  sm::io::OutputTransaction out;
  out.add((dir / "a.png").string(), "x");
  out.add_png((dir / "b.png").string(), cv::Mat(2, 3, CV_8UC1, cv::Scalar(7)));
  for (const auto& n : names_under(dir)) {
    INFO(n);
    CHECK(n.substr(n.size() - 4) != ".png");  // a killed command leaves nothing a *.png glob sees
    CHECK(n.front() == '.');
  }
  out.commit();
  CHECK(fs::exists(dir / "a.png"));
  CHECK(fs::exists(dir / "b.png"));
  CHECK(names_under(dir).size() == 2);
  fs::remove_all(dir);
}

TEST_CASE("an uncommitted transaction removes its files and the directories it made",
          "[output][sw]") {
  const fs::path dir = fresh("sm_out_roll_");
  {
    sm::io::OutputTransaction out;
    out.add((dir / "new" / "deeper" / "a.json").string(), "{}");
    out.add((dir / "b.json").string(), "{}");
    CHECK(fs::exists(dir / "new" / "deeper"));
  }  // an exception between staging and commit ends here
  CHECK(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST_CASE("a directory, an empty name or a doubled target is refused before writing",
          "[output][sw]") {
  const fs::path dir = fresh("sm_out_bad_");
  sm::io::OutputTransaction out;
  CHECK_THROWS_WITH(out.add(dir.string(), "x"), Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(out.add("", "x"), Catch::Contains("output = ''"));
  out.add((dir / "a.txt").string(), "x");
  CHECK_THROWS_WITH(out.add((dir / "a.txt").string(), "y"), Catch::Contains("written twice"));
  out.rollback();
  CHECK(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST_CASE("a reserved file is written by its own writer and committed with the rest",
          "[output][sw]") {
  const fs::path dir = fresh("sm_out_res_");
  sm::io::OutputTransaction out;
  const std::string tmp = out.reserve((dir / "trace.fst").string());
  CHECK(tmp == (dir / ".trace.fst.part").string());
  { std::ofstream(tmp) << "wave"; }
  CHECK_FALSE(fs::exists(dir / "trace.fst"));
  out.commit();
  CHECK(fs::exists(dir / "trace.fst"));
  CHECK_FALSE(fs::exists(tmp));
  fs::remove_all(dir);
}
