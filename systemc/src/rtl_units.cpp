// SPDX-License-Identifier: MIT
// The factory of the Verilated wrappers (rtl_units.hpp): the matching units in rtl_units_match.cpp,
// the front in rtl_units_front.cpp, what they share in rtl_units_wrapper.hpp.
#include "sm/board/rtl_units.hpp"

#include <stdexcept>
#include <string>

#include "rtl_units_wrapper.hpp"
#include "sm/board/kinds.hpp"

namespace sm::board {

std::unique_ptr<Unit> make_rtl_unit(const Board& b, const Slot& s, const FrameData& data, int rows,
                                    int y_offset) {
  const std::string w = "slots." + s.name + ".impl = 'rtl': ";
  if (!kind_info(s.kind).rtl) {
    throw std::invalid_argument(w + "only " +
                                kind_names([](const KindInfo& k) { return k.rtl; }, " and ") +
                                " have an RTL wrapper");
  }
  if (s.kind == Kind::Front) {
#ifdef SM_BOARD_HAVE_FRONT_RTL
    return rtl_detail::make_front_unit(b, s, data);
#else
    throw std::invalid_argument(w + "this build has no Verilated sm_front (SM_RTL_UNITS)");
#endif
  }
  // The other kinds with a wrapper (kind table: rtl) are the matching units.
#ifdef SM_BOARD_HAVE_MATCH_RTL
  return rtl_detail::make_match_unit(b, s, data, rows, y_offset);
#else
  (void)rows;
  (void)y_offset;
  throw std::invalid_argument(w + "this build has no Verilated matching units (SM_RTL_UNITS)");
#endif
}

bool install_rtl_units() {
  set_rtl_factory(make_rtl_unit);
  return true;
}

}  // namespace sm::board
