// SPDX-License-Identifier: MIT
// Test helpers: a BoardSim on the built-in scene rendered at the board's size.
#pragma once

#include <memory>
#include <string>

#include "sm/board/board.hpp"

namespace sm::board::test {

struct Sim {
  Board board;
  BoardInput input;
  std::unique_ptr<BoardSim> sim;
};

inline Sim make_sim(const std::string& text) {
  Sim s;
  s.board = parse_board(text);
  s.input = builtin_input(s.board);
  s.sim = std::make_unique<BoardSim>(s.board, make_frame_data(s.board, s.input));
  return s;
}

}  // namespace sm::board::test
