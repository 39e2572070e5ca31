# SPDX-License-Identifier: MIT
# Host software: image I/O (OpenCV), table generation, post-processing, renderer, CLI.
# Sources are globbed: a new module is a new file in src/, a new sub-command a new app/cmd_*.cpp.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)  # plots (cairo memory device)

file(GLOB SM_SW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sm_sw ${SM_SW_SOURCES})
target_include_directories(sm_sw PUBLIC include)
target_include_directories(sm_sw SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(sm_sw PUBLIC sm_golden ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json
                      yaml-cpp PRIVATE PkgConfig::PLPLOT sm_warnings)

file(GLOB SM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(stereomachine ${SM_APP_SOURCES})
target_link_libraries(stereomachine PRIVATE sm_sw CLI11::CLI11 sm_warnings)
set_target_properties(stereomachine PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Benchmarks: one executable per bench/bench_<name>.cpp, built into build/.
file(GLOB SM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_*.cpp)
foreach(src ${SM_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sm_sw sm_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endforeach()
