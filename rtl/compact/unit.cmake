# SPDX-License-Identifier: MIT
# Compact geometry-compensation tables: the per-camera coordinate generator (sm_gc_compact, with
# its node memory sm_gc_table_mem and sm_gc_bilerp) and sm_gc in its compact mode (Compact = 1).
set(SM_COMPACT_DIR ${SM_UNIT_DIR})
set(SM_COMPACT_GEN_SOURCES ${SM_RTL_DIR}/gc/sm_gc_table_mem.sv ${SM_COMPACT_DIR}/sm_gc_bilerp.sv
    ${SM_COMPACT_DIR}/sm_gc_compact.sv)
set(SM_COMPACT_GC_SOURCES ${SM_RTL_DIR}/prim/sm_stream_fifo.sv ${SM_RTL_DIR}/gc/sm_gc_interp.sv
    ${SM_RTL_DIR}/gc/sm_gc_coord.sv ${SM_COMPACT_GEN_SOURCES}
    ${SM_COMPACT_DIR}/sm_gc_addr_compact.sv ${SM_RTL_DIR}/gc/sm_gc.sv)

sm_rtl_lint(${SM_COMPACT_DIR}/sm_gc_bilerp.sv)
sm_rtl_lint(${SM_COMPACT_DIR}/sm_gc_compact.sv DEPS ${SM_RTL_DIR}/gc/sm_gc_table_mem.sv
            ${SM_COMPACT_DIR}/sm_gc_bilerp.sv)
sm_rtl_lint(${SM_COMPACT_DIR}/sm_gc_addr_compact.sv DEPS ${SM_COMPACT_GEN_SOURCES})
# sm_gc's own lint test (rtl/gc) elaborates the full-table mode; this one the compact mode.
add_test(NAME lint_sm_gc_compact_mode
         COMMAND verilator --lint-only -Wall --top-module sm_gc -GCompact=1 -I${SM_RTL_DIR}/pkg
                 ${SM_VLT} ${SM_RTL_PKG} ${SM_COMPACT_GC_SOURCES})
set_tests_properties(lint_sm_gc_compact_mode PROPERTIES LABELS "rtl;lint")

# The generator alone (camera >= 1, 4 lanes): every entry against sm::compact::expand.
sm_verilate(NAME sm_gc_compact TOP sm_gc_compact SOURCES ${SM_COMPACT_GEN_SOURCES}
            PARAMS -GCam=1 -GLanes=4 -GNodes=1024)

# sm_gc in compact mode: 3 cameras x 4 lanes and 2 cameras x 1 lane, memories as the gc models
# (MaxDisp 16 allows segments of 4 with 4 lanes; MaxSegs = MaxDisp).
foreach(set "3;4" "2;1")
  list(GET set 0 cams)
  list(GET set 1 lanes)
  sm_verilate(NAME sm_gc_compact_n${cams}_p${lanes} TOP sm_gc SOURCES ${SM_COMPACT_GC_SOURCES}
              PARAMS -GCompact=1 -GNumCams=${cams} -GLanes=${lanes} -GMaxWidth=32 -GMaxHeight=24
                     -GMaxDisp=16)
endforeach()

sm_rtl_test(test_compact_rtl SOURCES ${PROJECT_SOURCE_DIR}/tests/rtl/test_compact_rtl.cpp)
sm_rtl_test(test_rtl_gc_compact SOURCES ${PROJECT_SOURCE_DIR}/tests/rtl/test_gc_compact.cpp)
