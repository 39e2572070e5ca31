# SPDX-License-Identifier: MIT
# Matching units: SAD, SSAD, min-finder (docs/rtl.md). The testbenches drive the three units of
# the wrapper sm_match_bench, one Verilated model per lane count: 1, 3, 8 and 16 lanes with 2, 4, 6
# and 3 cameras, 40 x 24 px, 16 disparities (40 for 16 lanes, so that it too sees several groups
# per pixel). Four models cover every unit at 1 lane, a count that is no power of two, 8 and the
# largest legal count, within the CI build budget. The board's RTL wrappers use the three units of
# each parameter set as separate models (V{sm_sad,sm_ssad,sm_min_find}_p<lanes>).
set(SM_MATCH_DIR ${SM_UNIT_DIR})
set(SM_MATCH_PRIM ${SM_RTL_DIR}/prim/sm_stream_fifo.sv ${SM_RTL_DIR}/prim/sm_stream_reg.sv)
set(SM_MATCH_UNITS ${SM_MATCH_DIR}/sm_sad.sv ${SM_MATCH_DIR}/sm_ssad.sv
    ${SM_MATCH_DIR}/sm_min_find.sv)

foreach(file ${SM_MATCH_UNITS})
  sm_rtl_lint(${file} DEPS ${SM_MATCH_PRIM})
endforeach()
sm_rtl_lint(${SM_MATCH_DIR}/sm_match_bench.sv DEPS ${SM_MATCH_PRIM} ${SM_MATCH_UNITS})

foreach(model "p1;2;1;16" "p3;4;3;16" "p8;6;8;16" "p16;3;16;40")
  list(GET model 0 name)
  list(GET model 1 cams)
  list(GET model 2 lanes)
  list(GET model 3 disp)
  sm_verilate(NAME sm_match_bench_${name} TOP sm_match_bench
              SOURCES ${SM_MATCH_PRIM} ${SM_MATCH_UNITS} ${SM_MATCH_DIR}/sm_match_bench.sv
              PARAMS -GNumCams=${cams} -GLanes=${lanes} -GMaxWidth=40 -GMaxHeight=24
                     -GMaxDisp=${disp})
  # The same units as separate top-level models, for the board's RTL wrappers
  # (systemc/src/rtl_units.cpp): a slot evaluates its own unit only, not all three of the bench.
  sm_verilate(NAME sm_sad_${name} TOP sm_sad
              SOURCES ${SM_MATCH_PRIM} ${SM_MATCH_DIR}/sm_sad.sv
              PARAMS -GNumCams=${cams} -GLanes=${lanes})
  sm_verilate(NAME sm_ssad_${name} TOP sm_ssad
              SOURCES ${SM_MATCH_PRIM} ${SM_MATCH_DIR}/sm_ssad.sv
              PARAMS -GLanes=${lanes} -GMaxWidth=40 -GMaxHeight=24 -GMaxDisp=${disp})
  sm_verilate(NAME sm_min_find_${name} TOP sm_min_find
              SOURCES ${SM_MATCH_PRIM} ${SM_MATCH_DIR}/sm_min_find.sv
              PARAMS -GLanes=${lanes} -GMaxDisp=${disp})
endforeach()

# Negative tests: the elaboration-time parameter checks fire.
foreach(check "sm_sad;-GNumCams=7;NumCams must be 2..6"
              "sm_ssad;-GLanes=17;Lanes must be 1..16"
              "sm_min_find;-GMaxDisp=257;MaxDisp must be 1..256")
  list(GET check 0 top)
  list(GET check 1 param)
  list(GET check 2 message)
  add_test(NAME rtl_${top}_bad_param_rejected
           COMMAND verilator --lint-only --top-module ${top} -I${SM_RTL_DIR}/pkg ${param}
                   ${SM_RTL_PKG} ${SM_MATCH_PRIM} ${SM_MATCH_DIR}/${top}.sv)
  set_tests_properties(rtl_${top}_bad_param_rejected PROPERTIES LABELS rtl
                       PASS_REGULAR_EXPRESSION "${message}")
endforeach()

set(SM_MATCH_TESTS ${PROJECT_SOURCE_DIR}/tests/rtl)
sm_rtl_test(test_rtl_match SOURCES ${SM_MATCH_TESTS}/test_sad.cpp ${SM_MATCH_TESTS}/test_ssad.cpp
            ${SM_MATCH_TESTS}/test_min_find.cpp ${SM_MATCH_TESTS}/test_match_chain.cpp)
