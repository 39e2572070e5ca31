# SPDX-License-Identifier: MIT
# sm_warnings: the project's warning and optimisation flags as an interface target.
add_library(sm_warnings INTERFACE)
target_compile_options(sm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(SM_NATIVE)
  add_compile_options(-march=native)
endif()
