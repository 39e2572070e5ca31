# SPDX-License-Identifier: MIT
# SM_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer on every target of the project.
# -fno-sanitize-recover=all makes the first UBSan report stop the process (by default UBSan prints
# and carries on, and a passing test would hide it); ASan always stops. A target that must not be
# checked for one kind (third-party code) says so itself with -fno-sanitize=<kind>.
if(SM_SANITIZE)
  set(SM_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all)
  add_compile_options(${SM_SANITIZE_FLAGS} -fno-omit-frame-pointer)
  add_link_options(${SM_SANITIZE_FLAGS})
endif()
