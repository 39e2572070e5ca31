# SPDX-License-Identifier: MIT
# RTL: Verilated models of the units (one static library, one Verilator runtime), a lint test per
# RTL file, the checks of the generated packages. Each unit folder rtl/<unit>/ has a unit.cmake that
# declares its models (sm_verilate) and its Catch2 testbench (sm_rtl_test); SM_RTL_UNITS selects
# folders (empty = all), so that work on one unit builds only that unit.
find_package(verilator 5 REQUIRED HINTS /usr/share/verilator $ENV{VERILATOR_ROOT})

set(SM_RTL_UNITS "" CACHE STRING "rtl/<unit> folders to build, ;-separated (empty = all)")
set(SM_RTL_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(SM_RTL_PKG ${SM_RTL_DIR}/pkg/sm_limits_pkg.sv ${SM_RTL_DIR}/pkg/sm_pkg.sv)
set(SM_VLT ${SM_RTL_DIR}/lint/verilator.vlt)
# Speed build: -O3 and fast X handling (CONVENTIONS.md section 8); assertions stay on.
set(SM_VERILATOR_ARGS --assert -O3 --x-assign fast --x-initial fast -Wno-lint -Wno-style
    -Wno-UNOPTFLAT)

# sm_generated_pkg(<test> <gen> <pkg>): the generator rtl/tools/<gen>.cpp (an executable
# build/<gen>) and a CTest <test> that the committed rtl/pkg/<pkg>.sv is its output.
function(sm_generated_pkg test gen pkg)
  add_executable(${gen} tools/${gen}.cpp)
  target_link_libraries(${gen} PRIVATE sm_golden)
  set_target_properties(${gen} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  add_test(NAME ${test}
           COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:${gen}>
                   -DPKG=${SM_RTL_DIR}/pkg/${pkg}.sv -P ${SM_RTL_DIR}/tools/check_pkg.cmake)
  set_tests_properties(${test} PROPERTIES LABELS rtl)
endfunction()
# The limits package (sm/golden/limits.hpp) and the stream beat package (sm/golden/beats.hpp).
sm_generated_pkg(rtl_limits_pkg_up_to_date gen_sm_limits_pkg sm_limits_pkg)
sm_generated_pkg(rtl_sm_pkg_up_to_date gen_sm_pkg sm_pkg)

# All Verilated models live in one library so the Verilator runtime is compiled once.
add_library(sm_vmodels STATIC ${SM_RTL_DIR}/tools/vmodels_anchor.cpp)
target_compile_features(sm_vmodels PUBLIC cxx_std_17)

# sm_verilate(NAME <prefix> TOP <module> SOURCES <sv...> [PARAMS -GName=Value ...])
# Builds class V<prefix>; one NAME per parameter set.
function(sm_verilate)
  cmake_parse_arguments(V "" "NAME;TOP" "SOURCES;PARAMS" ${ARGN})
  verilate(sm_vmodels PREFIX V${V_NAME} TOP_MODULE ${V_TOP}
           SOURCES ${SM_VLT} ${SM_RTL_PKG} ${V_SOURCES}
           INCLUDE_DIRS ${SM_RTL_DIR}/pkg
           VERILATOR_ARGS ${SM_VERILATOR_ARGS} ${V_PARAMS})
endfunction()

# sm_rtl_lint(<file.sv> [DEPS <sv...>]): `verilator --lint-only -Wall` on one file, its module
# named like the file, waivers only from rtl/lint/verilator.vlt.
function(sm_rtl_lint file)
  cmake_parse_arguments(L "" "" "DEPS" ${ARGN})
  get_filename_component(stem ${file} NAME_WE)
  add_test(NAME lint_${stem}
           COMMAND verilator --lint-only -Wall --top-module ${stem} -I${SM_RTL_DIR}/pkg
                   ${SM_VLT} ${SM_RTL_PKG} ${L_DEPS} ${file})
  set_tests_properties(lint_${stem} PROPERTIES LABELS "rtl;lint")
endfunction()

# sm_rtl_test(<name> SOURCES <cpp...> [LABELS <extra labels, e.g. slow>]): a Catch2 testbench
# linked to the models, the golden model and sw/.
function(sm_rtl_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LABELS" ${ARGN})
  if(NOT TARGET sm_test_main)
    return()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtl)
  target_link_libraries(${name} PRIVATE sm_test_main sm_vmodels sm_sw)
  target_compile_definitions(${name} PRIVATE
    SM_CONFIGS="${PROJECT_SOURCE_DIR}/configs"
    SM_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
    SM_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data"
    SM_TEST_TMP="${PROJECT_BINARY_DIR}/rtl_tmp")
  catch_discover_tests(${name} PROPERTIES LABELS "rtl;${T_LABELS}" SKIP_REGULAR_EXPRESSION "SKIPPED:")
endfunction()

add_test(NAME lint_sm_pkg
         COMMAND verilator --lint-only -Wall -I${SM_RTL_DIR}/pkg ${SM_VLT} ${SM_RTL_PKG})
set_tests_properties(lint_sm_pkg PROPERTIES LABELS "rtl;lint")
file(GLOB SM_RTL_UNIT_FILES CONFIGURE_DEPENDS ${SM_RTL_DIR}/*/unit.cmake)
list(SORT SM_RTL_UNIT_FILES)
foreach(unit_file ${SM_RTL_UNIT_FILES})
  get_filename_component(unit_dir ${unit_file} DIRECTORY)
  get_filename_component(unit ${unit_dir} NAME)
  if(SM_RTL_UNITS STREQUAL "" OR unit IN_LIST SM_RTL_UNITS)
    set(SM_UNIT_DIR ${unit_dir})
    include(${unit_file})
  endif()
endforeach()
