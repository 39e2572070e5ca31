# SPDX-License-Identifier: MIT
# The whole RTL chain (needs the prim, front, gc and match folders) and its Tsukuba regression.
if(NOT (SM_RTL_UNITS STREQUAL "" OR ("front" IN_LIST SM_RTL_UNITS AND "gc" IN_LIST SM_RTL_UNITS
        AND "match" IN_LIST SM_RTL_UNITS)))
  return()
endif()
set(SM_CHAIN_SOURCES
  ${SM_RTL_DIR}/prim/sm_stream_fifo.sv ${SM_RTL_DIR}/prim/sm_stream_reg.sv
  ${SM_RTL_DIR}/front/sm_digitizer.sv ${SM_RTL_DIR}/front/sm_log_conv.sv
  ${SM_RTL_DIR}/front/sm_compress.sv ${SM_RTL_DIR}/front/sm_front.sv
  ${SM_RTL_DIR}/gc/sm_gc.sv ${SM_RTL_DIR}/gc/sm_gc_addr_full.sv ${SM_RTL_DIR}/gc/sm_gc_coord.sv
  ${SM_RTL_DIR}/gc/sm_gc_interp.sv ${SM_RTL_DIR}/gc/sm_gc_table_mem.sv
  ${SM_RTL_DIR}/match/sm_sad.sv ${SM_RTL_DIR}/match/sm_ssad.sv ${SM_RTL_DIR}/match/sm_min_find.sv)
sm_rtl_lint(${SM_UNIT_DIR}/sm_chain.sv DEPS ${SM_CHAIN_SOURCES})
sm_verilate(NAME sm_chain_tsukuba TOP sm_chain SOURCES ${SM_CHAIN_SOURCES} ${SM_UNIT_DIR}/sm_chain.sv
            PARAMS -GNumCams=5 -GLanes=4 -GMaxWidth=384 -GMaxHeight=288 -GMaxDisp=16 -GLogSize=11)
sm_rtl_test(test_rtl_chain SOURCES ${PROJECT_SOURCE_DIR}/tests/rtl/test_chain.cpp)
