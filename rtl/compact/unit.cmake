# SPDX-License-Identifier: MIT
# Compact geometry-compensation table: streaming expansion of one camera (sm_gc_compact).
set(SM_COMPACT_DIR ${SM_UNIT_DIR})
set(SM_COMPACT_SOURCES ${SM_RTL_DIR}/prim/sm_stream_fifo.sv ${SM_RTL_DIR}/prim/sm_stream_reg.sv
    ${SM_COMPACT_DIR}/sm_gc_compact.sv)

sm_rtl_lint(${SM_COMPACT_DIR}/sm_gc_compact.sv DEPS ${SM_RTL_DIR}/prim/sm_stream_fifo.sv
            ${SM_RTL_DIR}/prim/sm_stream_reg.sv)

# One model: cfg_* cover every run-time size of the test.
sm_verilate(NAME sm_gc_compact TOP sm_gc_compact SOURCES ${SM_COMPACT_SOURCES}
            PARAMS -GMaxWidth=32 -GMaxHeight=16 -GMaxDisp=16 -GMaxNodes=512)

sm_rtl_test(test_compact_rtl SOURCES ${PROJECT_SOURCE_DIR}/tests/rtl/test_compact_rtl.cpp)
