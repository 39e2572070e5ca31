# SPDX-License-Identifier: MIT
# Host software: image I/O (OpenCV), table generation, post-processing, renderer, CLI.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(sm_sw
  src/io.cpp
  src/lut.cpp
  src/post.cpp
  src/eval.cpp
  src/render.cpp)
target_include_directories(sm_sw PUBLIC include)
target_include_directories(sm_sw SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(sm_sw PUBLIC sm_golden ${OpenCV_LIBS} Eigen3::Eigen PRIVATE sm_warnings)

add_executable(stereomachine app/stereomachine.cpp)
target_link_libraries(stereomachine PRIVATE sm_sw CLI11::CLI11 nlohmann_json::nlohmann_json
                      sm_warnings)
set_target_properties(stereomachine PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_golden bench/bench_golden.cpp)
target_link_libraries(bench_golden PRIVATE sm_sw sm_warnings)
set_target_properties(bench_golden PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
