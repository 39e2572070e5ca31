# SPDX-License-Identifier: MIT
# Front end: digitizer, LoG convolver, compressor (one camera's path from pixels to 4-bit codes),
# and sm_front (LoG + compressor of every camera in lock step, joined into the codes beat).
set(SM_FRONT_DIR ${SM_UNIT_DIR})
set(SM_FRONT_PRIM ${SM_RTL_DIR}/prim/sm_stream_fifo.sv ${SM_RTL_DIR}/prim/sm_stream_reg.sv)

foreach(unit sm_digitizer sm_log_conv sm_compress)
  sm_rtl_lint(${SM_FRONT_DIR}/${unit}.sv DEPS ${SM_FRONT_PRIM})
endforeach()
sm_rtl_lint(${SM_FRONT_DIR}/sm_front.sv DEPS ${SM_FRONT_PRIM} ${SM_FRONT_DIR}/sm_log_conv.sv
            ${SM_FRONT_DIR}/sm_compress.sv)

sm_verilate(NAME sm_digitizer TOP sm_digitizer
            SOURCES ${SM_FRONT_PRIM} ${SM_FRONT_DIR}/sm_digitizer.sv)
sm_verilate(NAME sm_compress TOP sm_compress
            SOURCES ${SM_FRONT_PRIM} ${SM_FRONT_DIR}/sm_compress.sv)
# One model per kernel side; cfg_width/height/coef cover every size and kernel at run time.
foreach(size 3 11 15)
  sm_verilate(NAME sm_log_conv_s${size} TOP sm_log_conv
              SOURCES ${SM_FRONT_PRIM} ${SM_FRONT_DIR}/sm_log_conv.sv
              PARAMS -GSize=${size} -GMaxWidth=64 -GMaxHeight=64)
endforeach()

# sm_front for the board's `front` slot (impl: rtl, systemc/src/rtl_units.cpp): 6 cameras serve
# every camera count (unused cameras get the same handshake and zero pixels), kernel sides 11 (the
# default) and 3, frames up to 64 x 64.
foreach(size 3 11)
  sm_verilate(NAME sm_front_s${size} TOP sm_front
              SOURCES ${SM_FRONT_PRIM} ${SM_FRONT_DIR}/sm_log_conv.sv ${SM_FRONT_DIR}/sm_compress.sv
                      ${SM_FRONT_DIR}/sm_front.sv
              PARAMS -GNumCams=6 -GLogSize=${size} -GMaxWidth=64 -GMaxHeight=64)
endforeach()

# Negative tests: the elaboration-time parameter checks fire.
add_test(NAME rtl_log_conv_even_size_rejected
         COMMAND verilator --lint-only -I${SM_RTL_DIR}/pkg -GSize=10 ${SM_RTL_PKG} ${SM_FRONT_PRIM}
                 ${SM_FRONT_DIR}/sm_log_conv.sv)
set_tests_properties(rtl_log_conv_even_size_rejected PROPERTIES LABELS rtl
                     PASS_REGULAR_EXPRESSION "Size must be odd")
add_test(NAME rtl_log_conv_size17_rejected
         COMMAND verilator --lint-only -I${SM_RTL_DIR}/pkg -GSize=17 ${SM_RTL_PKG} ${SM_FRONT_PRIM}
                 ${SM_FRONT_DIR}/sm_log_conv.sv)
set_tests_properties(rtl_log_conv_size17_rejected PROPERTIES LABELS rtl
                     PASS_REGULAR_EXPRESSION "Size must be 3..15")

add_test(NAME rtl_front_numcams7_rejected
         COMMAND verilator --lint-only -I${SM_RTL_DIR}/pkg -GNumCams=7 --top-module sm_front
                 ${SM_RTL_PKG} ${SM_FRONT_PRIM} ${SM_FRONT_DIR}/sm_log_conv.sv
                 ${SM_FRONT_DIR}/sm_compress.sv ${SM_FRONT_DIR}/sm_front.sv)
set_tests_properties(rtl_front_numcams7_rejected PROPERTIES LABELS rtl
                     PASS_REGULAR_EXPRESSION "NumCams must be 2..6")

sm_rtl_test(test_rtl_front SOURCES ${PROJECT_SOURCE_DIR}/tests/rtl/test_front.cpp
            ${PROJECT_SOURCE_DIR}/tests/rtl/test_front_log.cpp)
