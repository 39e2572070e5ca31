// SPDX-License-Identifier: MIT
// stereomachine: command line of the stereo-machine tools. Each sub-command lives in its own
// cmd_<name>.cpp and registers itself (command.hpp); `stereomachine --help` lists them.
// Exit codes: 0 success, 2 bad input (an error naming the field and value; nothing written),
// 1 internal error.
#include <algorithm>
#include <cstdio>
#include <exception>

#include "command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"stereomachine: golden model, cycle model and host tools of a multi-baseline "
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
    app.exit(e);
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
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
