# SPDX-License-Identifier: MIT
# Stream crossbar (sm_stream_xbar), and the yosys synthesis smoke test of scripts/synth.
set(SM_XBAR_DIR ${SM_UNIT_DIR})
set(SM_XBAR_SOURCES ${SM_RTL_DIR}/prim/sm_stream_fifo.sv ${SM_RTL_DIR}/prim/sm_stream_reg.sv
    ${SM_XBAR_DIR}/sm_stream_xbar.sv)

sm_rtl_lint(${SM_XBAR_DIR}/sm_stream_xbar.sv
            DEPS ${SM_RTL_DIR}/prim/sm_stream_fifo.sv ${SM_RTL_DIR}/prim/sm_stream_reg.sv)

# Four models (payload 12 bits: eol at bit 11 = LockBit, source input at 10:9, sequence at 8:0):
# 4x4 (unicast, multicast, contention), 1x3 (multicast), 3x1 (contention, fairness), and 3x2
# arbitrating per beat (LockBit -1) with unregistered outputs (OutReg 0).
foreach(set "4x4;4;4;11;1" "1x3;1;3;11;1" "3x1;3;1;11;1" "3x2_beat;3;2;-1;0")
  list(GET set 0 tag)
  list(GET set 1 ni)
  list(GET set 2 no)
  list(GET set 3 lock)
  list(GET set 4 oreg)
  sm_verilate(NAME sm_xbar_${tag} TOP sm_stream_xbar SOURCES ${SM_XBAR_SOURCES}
              PARAMS -GNumInp=${ni} -GNumOut=${no} -GWidth=12 -GLockBit=${lock} -GOutReg=${oreg})
endforeach()

# Negative tests: the elaboration-time parameter checks fire.
add_test(NAME rtl_xbar_numinp17_rejected
         COMMAND verilator --lint-only -I${SM_RTL_DIR}/pkg -GNumInp=17 --top-module sm_stream_xbar
                 ${SM_RTL_PKG} ${SM_XBAR_SOURCES})
set_tests_properties(rtl_xbar_numinp17_rejected PROPERTIES LABELS rtl
                     PASS_REGULAR_EXPRESSION "NumInp must be 1..16")
add_test(NAME rtl_xbar_lockbit_rejected
         COMMAND verilator --lint-only -I${SM_RTL_DIR}/pkg -GWidth=8 -GLockBit=8
                 --top-module sm_stream_xbar ${SM_RTL_PKG} ${SM_XBAR_SOURCES})
set_tests_properties(rtl_xbar_lockbit_rejected PROPERTIES LABELS rtl
                     PASS_REGULAR_EXPRESSION "LockBit must be -1")

sm_rtl_test(test_rtl_xbar SOURCES ${PROJECT_SOURCE_DIR}/tests/rtl/test_xbar.cpp)

# yosys synthesis of the FIFO and the crossbar (scripts/synth, docs/synthesis.md): fails when
# yosys fails on either. About 10 s.
find_program(SM_YOSYS yosys)
if(SM_YOSYS)
  add_test(NAME synth_xbar_fifo
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/synth sm_stream_fifo sm_stream_xbar)
  set_tests_properties(synth_xbar_fifo PROPERTIES LABELS "rtl;synth" TIMEOUT 120)
else()
  message(STATUS "yosys not found: no synthesis test")
endif()
