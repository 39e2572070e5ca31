# SPDX-License-Identifier: MIT
# Stream primitives: FIFO, register slice, crossbar.
set(SM_PRIM_DIR ${SM_UNIT_DIR})
sm_rtl_lint(${SM_PRIM_DIR}/sm_stream_fifo.sv)
sm_rtl_lint(${SM_PRIM_DIR}/sm_stream_reg.sv DEPS ${SM_PRIM_DIR}/sm_stream_fifo.sv)

foreach(depth 1 2 5)
  sm_verilate(NAME sm_stream_fifo_d${depth} TOP sm_stream_fifo
              SOURCES ${SM_PRIM_DIR}/sm_stream_fifo.sv PARAMS -GWidth=10 -GDepth=${depth})
endforeach()

# Negative test: the elaboration-time parameter check fires (Depth = 0).
add_test(NAME rtl_fifo_depth0_rejected
         COMMAND verilator --lint-only -I${SM_RTL_DIR}/pkg -GDepth=0 ${SM_PRIM_DIR}/sm_stream_fifo.sv)
set_tests_properties(rtl_fifo_depth0_rejected PROPERTIES LABELS rtl
                     PASS_REGULAR_EXPRESSION "Depth must be >= 1")

sm_rtl_test(test_rtl_prim SOURCES ${PROJECT_SOURCE_DIR}/tests/rtl/test_fifo.cpp
            ${PROJECT_SOURCE_DIR}/tests/rtl/test_beats.cpp)
