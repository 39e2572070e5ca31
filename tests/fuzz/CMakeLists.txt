# SPDX-License-Identifier: MIT
# The bad-input regression guard: seeded mutants of the shipped board and rig files and bad values
# of every numeric option, each run through the stereomachine CLI (label fuzz, and sc for the
# board cases, sw for the others). A few minutes on 2 cores; SM_FUZZ_SEED picks another sample,
# SM_FUZZ_FINDINGS=FILE appends every failing case to FILE.
add_executable(test_fuzz fuzz.cpp yaml_mutants.cpp test_fuzz_files.cpp test_fuzz_options.cpp)
target_link_libraries(test_fuzz PRIVATE sm_test_main sm_sw sm_warnings)
target_compile_definitions(test_fuzz PRIVATE SM_CLI="$<TARGET_FILE:stereomachine>"
  SM_CONFIGS="${PROJECT_SOURCE_DIR}/configs"
  SM_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
add_dependencies(test_fuzz stereomachine)
catch_discover_tests(test_fuzz TEST_SPEC "[sc]" PROPERTIES LABELS "sc;fuzz" TIMEOUT 1200
                     SKIP_REGULAR_EXPRESSION "SKIPPED:")
catch_discover_tests(test_fuzz TEST_SPEC "[sw]" PROPERTIES LABELS "sw;fuzz" TIMEOUT 1200
                     SKIP_REGULAR_EXPRESSION "SKIPPED:")
