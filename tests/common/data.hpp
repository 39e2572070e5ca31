// SPDX-License-Identifier: MIT
// Where the tests find the shared data: $SM_SHARED_DATA, else ../shared/data beside the source tree,
// else /work/shared/data (this workplace's checkout layout, for clones made elsewhere).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace sm::test {

inline std::string shared_data() {
  if (const char* env = std::getenv("SM_SHARED_DATA")) return env;
  for (const char* dir : {SM_SHARED_DATA, "/work/shared/data"}) {
    if (std::filesystem::exists(std::filesystem::path(dir) / "tsukuba")) return dir;
  }
  return SM_SHARED_DATA;
}

}  // namespace sm::test
