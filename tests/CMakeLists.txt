# SPDX-License-Identifier: MIT
# Catch2 tests, registered with CTest and labelled golden / sw / system / slow.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(sm_test_main OBJECT test_main.cpp)
target_link_libraries(sm_test_main PUBLIC Catch2::Catch2)

# One executable per folder; every test_*.cpp in it is part of it.
file(GLOB SM_TEST_GOLDEN CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/golden/test_*.cpp)
file(GLOB SM_TEST_SW CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sw/test_*.cpp)
file(GLOB SM_TEST_SYSTEM CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/system/test_*.cpp)
file(GLOB SM_TEST_SLOW CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slow/test_*.cpp)

add_executable(test_golden ${SM_TEST_GOLDEN})
target_link_libraries(test_golden PRIVATE sm_test_main sm_golden sm_warnings)
catch_discover_tests(test_golden PROPERTIES LABELS golden)

add_executable(test_sw ${SM_TEST_SW})
target_link_libraries(test_sw PRIVATE sm_test_main sm_sw sm_warnings)
target_compile_definitions(test_sw PRIVATE SM_CLI="$<TARGET_FILE:stereomachine>"
  SM_CONFIGS="${PROJECT_SOURCE_DIR}/configs" SM_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  SM_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  SM_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
add_dependencies(test_sw stereomachine)
catch_discover_tests(test_sw PROPERTIES LABELS sw SKIP_REGULAR_EXPRESSION "SKIPPED:")

add_executable(test_system ${SM_TEST_SYSTEM})
target_link_libraries(test_system PRIVATE sm_test_main sm_sw sm_warnings)
target_compile_definitions(test_system PRIVATE SM_CONFIGS="${PROJECT_SOURCE_DIR}/configs"
  SM_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  SM_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
catch_discover_tests(test_system PROPERTIES LABELS system SKIP_REGULAR_EXPRESSION "SKIPPED:")

# The bad-input regression guard (labels sc and sw, names `fuzz.*`).
add_subdirectory(fuzz)

# Long sweeps: label slow, left out of scripts/test (run them with scripts/test -L slow).
if(SM_TEST_SLOW)
  add_executable(test_slow ${SM_TEST_SLOW})
  target_link_libraries(test_slow PRIVATE sm_test_main sm_sw sm_warnings)
  target_compile_definitions(test_slow PRIVATE
    SM_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
    SM_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
  catch_discover_tests(test_slow PROPERTIES LABELS slow SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()

# Layout of the C++ sources (.clang-format); the second test proves the check can fail.
add_test(NAME lint_format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME lint_format_catches_unformatted
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format tests/data/lint/unformatted.cpp
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(lint_format lint_format_catches_unformatted PROPERTIES LABELS lint)
set_tests_properties(lint_format_catches_unformatted PROPERTIES
  PASS_REGULAR_EXPRESSION "1 of 1 C\\+\\+ files are not formatted")
