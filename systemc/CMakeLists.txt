# SPDX-License-Identifier: MIT
# The SystemC baseboard (docs/board.md): channel library, board configuration, cycle models, the
# SystemC engine, Verilated-RTL wrappers, the `simulate` and `sweep` CLI commands, tests, benches.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMC REQUIRED IMPORTED_TARGET systemc)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# GTKWave's FST writer/reader, compiled from the copy Debian's verilator package ships (it is
# what Verilator's own --trace-fst uses); needs zlib.
enable_language(C)
find_package(ZLIB REQUIRED)
find_path(SM_FST_DIR fstapi.c HINTS ${VERILATOR_ROOT}/include/gtkwave
          /usr/share/verilator/include/gtkwave NO_DEFAULT_PATH)
if(NOT SM_FST_DIR)
  message(FATAL_ERROR "fstapi.c (GTKWave's FST library) not found: install the verilator package")
endif()
add_library(sm_fst STATIC ${SM_FST_DIR}/fstapi.c ${SM_FST_DIR}/lz4.c ${SM_FST_DIR}/fastlz.c)
set_target_properties(sm_fst PROPERTIES LINKER_LANGUAGE C POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(sm_fst PRIVATE FST_CONFIG_INCLUDE="fst_config.h")
target_include_directories(sm_fst SYSTEM PUBLIC ${SM_FST_DIR})
target_compile_options(sm_fst PRIVATE -w)
if(SM_SANITIZE)
  # On x86 fstapi.c defines FST_DO_MISALIGNED_OPS and then loads and stores 32-bit words through
  # byte pointers that are not 4-byte aligned (lines 858, 1366 and 1431 of the copy Verilator
  # 5.006 ships), which x86 allows but C calls undefined: UBSan's alignment check would stop every
  # `simulate --trace`. Third-party code: only that check is left out, and only for this
  # library; the address checks and every other UB check stay on.
  target_compile_options(sm_fst PRIVATE -fno-sanitize=alignment)
endif()
target_link_libraries(sm_fst PUBLIC ZLIB::ZLIB)

# Board configuration (reading, checks), the table of module kinds, cycle models, board, report,
# waveforms: no SystemC (the plain clock loop runs them too).
# The cost data (configs/cost/*.json, docs/cost.md) is built into the program.
set(SM_COST_DIR ${PROJECT_SOURCE_DIR}/configs/cost)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SM_COST_DIR}/resources.json
             ${SM_COST_DIR}/devices.json ${SM_COST_DIR}/energy.json src/cost_data.cpp.in)
file(READ ${SM_COST_DIR}/resources.json SM_COST_RESOURCES)
file(READ ${SM_COST_DIR}/devices.json SM_COST_DEVICES)
file(READ ${SM_COST_DIR}/energy.json SM_COST_ENERGY)
configure_file(src/cost_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/cost_data.cpp @ONLY)
add_library(sm_board STATIC src/config_parse.cpp src/config_check.cpp src/kinds.cpp
            src/frame_data.cpp src/models.cpp src/board.cpp src/plot.cpp src/wave.cpp
            src/cost.cpp src/cost_lib.cpp src/analytic.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/cost_data.cpp)
target_include_directories(sm_board PUBLIC include)
target_link_libraries(sm_board PUBLIC sm_golden yaml-cpp sm_sw nlohmann_json::nlohmann_json
                      PRIVATE sm_fst sm_warnings)

# The Verilated wrappers of the matching units (the models of rtl/match/unit.cmake) and of the
# front (sm_front, rtl/front/unit.cmake), each when its RTL folder is built.
set(SM_BOARD_HAVE_MATCH_RTL OFF)
if(SM_RTL_UNITS STREQUAL "" OR "match" IN_LIST SM_RTL_UNITS)
  set(SM_BOARD_HAVE_MATCH_RTL ON)
endif()
set(SM_BOARD_HAVE_FRONT_RTL OFF)
if(SM_RTL_UNITS STREQUAL "" OR "front" IN_LIST SM_RTL_UNITS)
  set(SM_BOARD_HAVE_FRONT_RTL ON)
endif()
if(SM_BOARD_HAVE_MATCH_RTL OR SM_BOARD_HAVE_FRONT_RTL)
  add_library(sm_board_rtl STATIC src/rtl_units.cpp src/rtl_units_match.cpp src/rtl_units_front.cpp)
  target_link_libraries(sm_board_rtl PUBLIC sm_board sm_vmodels)
  target_include_directories(sm_board_rtl SYSTEM PUBLIC ${VERILATOR_ROOT}/include)
  if(SM_BOARD_HAVE_MATCH_RTL)
    target_compile_definitions(sm_board_rtl PUBLIC SM_BOARD_HAVE_MATCH_RTL=1)
  endif()
  if(SM_BOARD_HAVE_FRONT_RTL)
    target_compile_definitions(sm_board_rtl PUBLIC SM_BOARD_HAVE_FRONT_RTL=1)
  endif()
else()
  add_library(sm_board_rtl STATIC src/rtl_units_none.cpp)
  target_link_libraries(sm_board_rtl PUBLIC sm_board)
endif()

# The SystemC engine: one SC_METHOD per module, channel commits in one update phase.
add_library(sm_board_sc STATIC src/sc_engine.cpp)
target_link_libraries(sm_board_sc PUBLIC sm_board_rtl PkgConfig::SYSTEMC PRIVATE sm_warnings)

# CLI: `stereomachine simulate` and `stereomachine sweep` (they self-register).
target_sources(stereomachine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app/cmd_simulate.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/app/cmd_sweep.cpp ${CMAKE_CURRENT_SOURCE_DIR}/app/sweep_spec.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/app/sweep_results.cpp ${CMAKE_CURRENT_SOURCE_DIR}/app/sweep_jobs.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/app/sweep_quality.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/app/detect_board.cpp)
target_include_directories(stereomachine PRIVATE ${PROJECT_SOURCE_DIR}/sw/app)
target_link_libraries(stereomachine PRIVATE sm_board_sc)

# Benchmarks.
file(GLOB SM_SC_BENCH CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_*.cpp)
foreach(src ${SM_SC_BENCH})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sm_board_sc sm_warnings)
  target_compile_definitions(${name} PRIVATE SM_CONFIGS="${PROJECT_SOURCE_DIR}/configs")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endforeach()

# Tests (label sc): config and models without SystemC in one executable, the SystemC engine in
# another (SystemC elaborates once per process; CTest runs every case in its own process anyway).
if(TARGET sm_test_main)
  set(SM_SC_TESTS ${PROJECT_SOURCE_DIR}/tests/sc)
  add_executable(test_sc ${SM_SC_TESTS}/test_config.cpp ${SM_SC_TESTS}/test_chan.cpp
                 ${SM_SC_TESTS}/test_board.cpp ${SM_SC_TESTS}/test_rtl_agree.cpp
                 ${SM_SC_TESTS}/test_report.cpp ${SM_SC_TESTS}/test_report_plot.cpp
                 ${SM_SC_TESTS}/test_kinds.cpp ${SM_SC_TESTS}/test_cost.cpp
                 ${SM_SC_TESTS}/test_frame_data.cpp ${SM_SC_TESTS}/test_analytic.cpp
                 ${SM_SC_TESTS}/test_schedule.cpp)
  target_link_libraries(test_sc PRIVATE sm_test_main sm_board_rtl sm_warnings)
  target_compile_definitions(test_sc PRIVATE SM_CONFIGS="${PROJECT_SOURCE_DIR}/configs"
                             SM_TEST_TMP="${PROJECT_BINARY_DIR}/sc_tmp")
  catch_discover_tests(test_sc PROPERTIES LABELS sc SKIP_REGULAR_EXPRESSION "SKIPPED:")

  add_executable(test_sc_engine ${SM_SC_TESTS}/test_sc_engine.cpp)
  target_link_libraries(test_sc_engine PRIVATE sm_test_main sm_board_sc sm_fst sm_warnings)
  target_compile_definitions(test_sc_engine PRIVATE SM_CONFIGS="${PROJECT_SOURCE_DIR}/configs"
                             SM_CLI="$<TARGET_FILE:stereomachine>"
                             SM_TEST_TMP="${PROJECT_BINARY_DIR}/sc_tmp")
  add_dependencies(test_sc_engine stereomachine)
  catch_discover_tests(test_sc_engine PROPERTIES LABELS sc SKIP_REGULAR_EXPRESSION "SKIPPED:")

  add_executable(test_sweep ${SM_SC_TESTS}/test_sweep.cpp)
  target_link_libraries(test_sweep PRIVATE sm_test_main sm_board sm_warnings)
  target_compile_definitions(test_sweep PRIVATE SM_CLI="$<TARGET_FILE:stereomachine>"
                             SM_TEST_TMP="${PROJECT_BINARY_DIR}/sc_tmp")
  add_dependencies(test_sweep stereomachine)
  catch_discover_tests(test_sweep PROPERTIES LABELS sc SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()
