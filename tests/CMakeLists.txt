# SPDX-License-Identifier: MIT
# Catch2 tests, registered with CTest and labelled golden / sw / system / slow.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(sm_test_main OBJECT test_main.cpp)
target_link_libraries(sm_test_main PUBLIC Catch2::Catch2)

add_executable(test_golden
  golden/test_digitizer.cpp
  golden/test_log.cpp
  golden/test_compress.cpp
  golden/test_gc.cpp
  golden/test_sad_ssad.cpp
  golden/test_min_find.cpp
  golden/test_pipeline.cpp)
target_link_libraries(test_golden PRIVATE sm_test_main sm_golden sm_warnings)
catch_discover_tests(test_golden PROPERTIES LABELS golden)

add_executable(test_sw
  sw/test_lut.cpp
  sw/test_post.cpp
  sw/test_render.cpp
  sw/test_cli.cpp)
target_link_libraries(test_sw PRIVATE sm_test_main sm_sw sm_warnings)
target_compile_definitions(test_sw PRIVATE SM_CLI="$<TARGET_FILE:stereomachine>")
add_dependencies(test_sw stereomachine)
catch_discover_tests(test_sw PROPERTIES LABELS sw)

add_executable(test_system system/test_real_data.cpp)
target_link_libraries(test_system PRIVATE sm_test_main sm_sw sm_warnings)
target_compile_definitions(test_system PRIVATE
  SM_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  SM_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
catch_discover_tests(test_system PROPERTIES LABELS system SKIP_REGULAR_EXPRESSION "SKIPPED:")
