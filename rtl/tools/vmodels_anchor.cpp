// SPDX-License-Identifier: MIT
// Keeps the sm_vmodels library non-empty when no RTL unit is selected (SM_RTL_UNITS).
namespace sm::rtl {
int vmodels_anchor() { return 0; }
}  // namespace sm::rtl
