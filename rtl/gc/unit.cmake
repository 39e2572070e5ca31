# SPDX-License-Identifier: MIT
# Geometry compensation: frame store, table memories, bilinear re-projection (sm_gc).
set(SM_GC_DIR ${SM_UNIT_DIR})
set(SM_GC_SOURCES ${SM_RTL_DIR}/prim/sm_stream_fifo.sv ${SM_GC_DIR}/sm_gc_interp.sv
    ${SM_GC_DIR}/sm_gc_coord.sv ${SM_GC_DIR}/sm_gc_table_mem.sv ${SM_GC_DIR}/sm_gc_addr_full.sv
    ${SM_GC_DIR}/sm_gc.sv)

sm_rtl_lint(${SM_GC_DIR}/sm_gc_interp.sv)
sm_rtl_lint(${SM_GC_DIR}/sm_gc_coord.sv)
sm_rtl_lint(${SM_GC_DIR}/sm_gc_table_mem.sv)
sm_rtl_lint(${SM_GC_DIR}/sm_gc_addr_full.sv DEPS ${SM_GC_DIR}/sm_gc_table_mem.sv)
sm_rtl_lint(${SM_GC_DIR}/sm_gc.sv DEPS ${SM_RTL_DIR}/prim/sm_stream_fifo.sv
            ${SM_GC_DIR}/sm_gc_interp.sv ${SM_GC_DIR}/sm_gc_coord.sv
            ${SM_GC_DIR}/sm_gc_table_mem.sv ${SM_GC_DIR}/sm_gc_addr_full.sv)

# Four parameter sets (the C++ compile of each model is the build cost): 2 and 6 cameras, 1 lane
# and the largest lane count tested (8), and an odd lane count. MaxHeight 24 is not a power of two
# (the frame store rounds it up); MaxDisp 12 is not a multiple of 8.
foreach(set "2;1" "6;1" "3;3" "6;8")
  list(GET set 0 cams)
  list(GET set 1 lanes)
  sm_verilate(NAME sm_gc_n${cams}_p${lanes} TOP sm_gc SOURCES ${SM_GC_SOURCES}
              PARAMS -GNumCams=${cams} -GLanes=${lanes} -GMaxWidth=32 -GMaxHeight=24
                     -GMaxDisp=12)
endforeach()

# The bilinear step alone, checked exhaustively.
sm_verilate(NAME sm_gc_interp TOP sm_gc_interp SOURCES ${SM_GC_DIR}/sm_gc_interp.sv)

# Negative test: the elaboration-time parameter check fires (NumCams = 7).
add_test(NAME rtl_gc_numcams7_rejected
         COMMAND verilator --lint-only -I${SM_RTL_DIR}/pkg -GNumCams=7 --top-module sm_gc
                 ${SM_RTL_PKG} ${SM_GC_SOURCES})
set_tests_properties(rtl_gc_numcams7_rejected PROPERTIES LABELS rtl
                     PASS_REGULAR_EXPRESSION "NumCams must be 2..6")

sm_rtl_test(test_rtl_gc SOURCES ${PROJECT_SOURCE_DIR}/tests/rtl/test_gc.cpp)
