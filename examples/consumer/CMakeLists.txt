# A project outside casevac's build that uses the installed core: configure it with
# CMAKE_PREFIX_PATH on the prefix `cmake --install build/native-release --prefix P` filled
# (README, "Use it from C++"; tests/CMakeLists.txt builds and runs it against a fresh install).
cmake_minimum_required(VERSION 3.25)
project(casevac_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(casevac 0.1 REQUIRED)
add_executable(optimum main.cpp)
target_link_libraries(optimum PRIVATE casevac::core)
