# SPDX-License-Identifier: MIT
# CTest script: fails when the committed sm_limits_pkg.sv differs from the generator's output.
execute_process(COMMAND ${GEN} OUTPUT_VARIABLE generated RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "gen_sm_limits_pkg failed (${rc})")
endif()
file(READ ${PKG} committed)
if(NOT generated STREQUAL committed)
  message(FATAL_ERROR "${PKG} is out of date: run build/gen_sm_limits_pkg ${PKG}")
endif()
