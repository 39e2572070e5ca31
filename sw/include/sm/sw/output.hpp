// SPDX-License-Identifier: MIT
// All-or-nothing outputs of one command (docs/formats.md, "Output files"): every file is first
// written under a hidden temporary name beside its target, and all are renamed together once
// everything succeeded.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sm::io {

/// \brief An output transaction: add() (or add_png(), reserve()) stages each file of a command
/// under the temporary name temp_name(target), commit() renames them all to their targets after
/// the command succeeded. Destroyed uncommitted (an error, an exception), it removes every
/// temporary and every directory it created. Temporary names never end in the target's
/// extension, so a killed command leaves no file a `*.png` or `*.json` glob picks up.
class OutputTransaction {
 public:
  OutputTransaction() = default;
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;
  ~OutputTransaction();

  /// Writes bytes to the temporary of path. Throws std::invalid_argument when path is empty,
  /// names a directory or is staged twice, std::runtime_error when the file cannot be written.
  void add(const std::string& path, const std::string& bytes);
  /// Encodes img as PNG (OpenCV) and stages it as add() does.
  void add_png(const std::string& path, const cv::Mat& img);
  /// Stages path for a writer that writes the file itself (a waveform trace): creates its
  /// directory, checks that the temporary can be created, and returns the temporary's name.
  std::string reserve(const std::string& path);
  /// Renames every staged file to its target, in the order staged.
  void commit();
  /// Removes the temporaries and the directories created so far (also done by the destructor).
  void rollback();
  /// Targets in the order staged.
  const std::vector<std::string>& paths() const { return targets_; }

  /// Throws std::invalid_argument when path cannot be a target (empty, a directory): for a
  /// command to check its outputs before it starts its work.
  static void check_target(const std::string& path);
  /// DIR/.NAME.part for DIR/NAME: hidden, and not ending in NAME's extension.
  static std::string temp_name(const std::string& path);

 private:
  std::string prepare(const std::string& path);
  std::vector<std::string> targets_;
  std::vector<std::string> temps_;
  std::vector<std::string> made_dirs_;  // outermost first
  bool done_ = false;
};

}  // namespace sm::io
