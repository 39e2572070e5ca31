// SPDX-License-Identifier: MIT
// stereomachine: command line of the stereo-machine tools. Each sub-command lives in its own
// cmd_<name>.cpp and registers itself (command.hpp); `stereomachine --help` lists them.
// Exit codes: 0 success, 2 bad input (an error naming the field and value; nothing written),
// 1 internal error. OpenCV's exceptions and running out of memory are bad input (exit 2); OpenCV's
// own log is off, so its warnings never precede the project's messages.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <new>

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>

#include "command.hpp"

int main(int argc, char** argv) {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  CLI::App app{
      "stereomachine: golden model, cycle model and host tools of a multi-baseline "
      "stereo machine"};
  app.require_subcommand(1);
  auto& commands = sm::cli::registry();
  std::sort(commands.begin(), commands.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, std::function<int()>>> subs;
  for (const auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    subs.emplace_back(sub, c.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\n", sm::cli::parse_error_message(app, e).c_str());
    if (dynamic_cast<const CLI::ExtrasError*>(&e) || dynamic_cast<const CLI::RequiredError*>(&e)) {
      std::fprintf(stderr, "Run with --help for more information.\n");
    }
    return sm::cli::kExitBadInput;
  }
  try {
    for (auto& [sub, action] : subs) {
      if (sub->parsed()) return action();
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return sm::cli::kExitBadInput;
  } catch (const std::runtime_error& e) {  // InputError, unreadable files
    std::fprintf(stderr, "error: %s\n", e.what());
    return sm::cli::kExitBadInput;
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "error: OpenCV refused the input in %s: %s\n", e.func.c_str(),
                 e.err.c_str());
    return sm::cli::kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "error: out of memory: the images, cameras and disparities asked for need "
                 "more memory than this machine gives (try fewer disparities or cameras, "
                 "or smaller images)\n");
    return sm::cli::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
