# SPDX-License-Identifier: MIT
# The bad-input regression guard: seeded mutants of the shipped board and rig files and bad values
# of every numeric option, each run through the stereomachine CLI. Label sc for the board cases,
# sw for the others; every name starts with "fuzz." (ctest -R "^fuzz\."). A few minutes on 2
# cores; SM_FUZZ_SEED=N draws another sample, SM_FUZZ_FINDINGS=FILE appends the failing cases.
add_executable(test_fuzz fuzz.cpp yaml_mutants.cpp test_fuzz_files.cpp test_fuzz_options.cpp)
target_link_libraries(test_fuzz PRIVATE sm_test_main sm_sw sm_warnings)
target_compile_definitions(test_fuzz PRIVATE SM_CLI="$<TARGET_FILE:stereomachine>"
  SM_CONFIGS="${PROJECT_SOURCE_DIR}/configs"
  SM_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data")
add_dependencies(test_fuzz stereomachine)
# One label per call: catch_discover_tests flattens a list-valued property.
foreach(label sc sw)
  catch_discover_tests(test_fuzz TEST_SPEC "[${label}]" TEST_PREFIX "fuzz."
                       PROPERTIES LABELS ${label} TIMEOUT 1200 SKIP_REGULAR_EXPRESSION "SKIPPED:")
endforeach()
