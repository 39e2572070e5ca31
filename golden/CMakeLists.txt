# SPDX-License-Identifier: MIT
# Golden model: plain C++17, no dependency but the standard library.
add_library(sm_golden
  src/params.cpp
  src/digitizer.cpp
  src/log_conv.cpp
  src/compress.cpp
  src/gc.cpp
  src/match.cpp
  src/pipeline.cpp
  src/compact.cpp
  src/table_source.cpp
  src/frame_config.cpp)
target_include_directories(sm_golden PUBLIC include)
target_link_libraries(sm_golden PRIVATE sm_warnings)
find_package(Threads REQUIRED)
target_link_libraries(sm_golden PUBLIC Threads::Threads)
