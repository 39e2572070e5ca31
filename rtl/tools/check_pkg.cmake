# SPDX-License-Identifier: MIT
# CTest script: fails when a committed generated package (PKG) differs from its generator's (GEN)
# output.
execute_process(COMMAND ${GEN} OUTPUT_VARIABLE generated RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${GEN} failed (${rc})")
endif()
file(READ ${PKG} committed)
if(NOT generated STREQUAL committed)
  message(FATAL_ERROR "${PKG} is out of date: run ${GEN} ${PKG}")
endif()
