# SPDX-License-Identifier: MIT
# stereo-machine: cycle model, golden model and host software of a multi-baseline stereo machine.
cmake_minimum_required(VERSION 3.22)
project(stereo_machine VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SM_NATIVE "Optimise for the building machine (-march=native)" ON)
option(SM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SM_BUILD_TESTS "Build the Catch2 tests" ON)
option(SM_BUILD_RTL "Verilate the RTL and build its testbenches" ON)
option(SM_BUILD_SYSTEMC "Build the SystemC baseboard model (needs SM_BUILD_RTL)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)

add_subdirectory(golden)
add_subdirectory(sw)

if(SM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SM_BUILD_RTL)
  add_subdirectory(rtl)
endif()
if(SM_BUILD_SYSTEMC AND SM_BUILD_RTL AND EXISTS ${PROJECT_SOURCE_DIR}/systemc/CMakeLists.txt)
  add_subdirectory(systemc)
endif()
