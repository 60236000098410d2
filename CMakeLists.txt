# casevac: reward-collecting UAV games, Q-learning, DQN, online optimization and the exact optimum.
# One portable C++20 core (core/), built natively (native/: the casevac CLI) and to WebAssembly
# (web/: the browser demonstrator); tests/ run the same doctest sources both ways.
cmake_minimum_required(VERSION 3.25)
project(casevac VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CASEVAC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CASEVAC_FUZZ "Also build the libFuzzer targets (clang; the native-debug preset does)" OFF)
option(CASEVAC_NATIVE_ARCH "Compile native code for the build machine's widest SIMD (-march=native)" OFF)
set(CASEVAC_GLPK_SOURCE_DIR "${CMAKE_SOURCE_DIR}/build/_deps/glpk-5.0" CACHE PATH
    "GLPK 5.0 sources (Debian source package) compiled with emcc for WebAssembly")

include(cmake/dependencies.cmake)
include(cmake/warnings.cmake)

# The native core also links into the Python module, a shared library.
if(NOT EMSCRIPTEN AND NOT CASEVAC_SANITIZE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
add_subdirectory(core)
if(EMSCRIPTEN)
  add_subdirectory(web web-build)  # the page itself is assembled in build/<preset>/web/
else()
  add_subdirectory(native)
  if(NOT CASEVAC_SANITIZE)
    add_subdirectory(python)
  endif()
endif()

enable_testing()
add_subdirectory(tests)
if(CASEVAC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
