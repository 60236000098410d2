# Compiler flags shared by every casevac target.
# -ffp-contract=off keeps floating point identical natively and in WebAssembly (no fused
# multiply-add on one side only); fast-math is never used.
add_library(casevac_flags INTERFACE)
target_compile_options(casevac_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -ffp-contract=off)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 warns falsely on "literal" + std::string (GCC bug 105651).
  target_compile_options(casevac_flags INTERFACE -Wno-restrict)
endif()
if(CASEVAC_SANITIZE)
  target_compile_options(casevac_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(casevac_flags INTERFACE -fsanitize=address,undefined)
endif()
if(CASEVAC_FUZZ)
  target_compile_options(casevac_flags INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(CASEVAC_NATIVE_ARCH AND NOT EMSCRIPTEN)
  target_compile_options(casevac_flags INTERFACE -march=native)
  # GCC 12's AVX-512 intrinsics (_mm512_undefined_*), inlined into Eigen's kernels, trip a false
  # -Wmaybe-uninitialized (GCC bug 105593, fixed in GCC 13).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(casevac_flags INTERFACE -Wno-maybe-uninitialized)
  endif()
endif()
