# casevac_core: the portable library (standard library, Eigen and GLPK only; nlohmann-json
# privately, header-only, to read scenario and network files). No I/O by path, no clock, no
# printing.
add_library(casevac_core STATIC
  casevac/adam.cpp
  casevac/check.cpp
  casevac/dqn.cpp
  casevac/exact.cpp
  casevac/game.cpp
  casevac/glpk_solver.cpp
  casevac/grid.cpp
  casevac/method.cpp
  casevac/mip.cpp
  casevac/mlp.cpp
  casevac/online.cpp
  casevac/online_estimate.cpp
  casevac/online_model.cpp
  casevac/optimal_method.cpp
  casevac/replay.cpp
  casevac/rng.cpp
  casevac/scenario.cpp
  casevac/scenario_json.cpp
  casevac/session.cpp
  casevac/tabular.cpp
)
target_include_directories(casevac_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(casevac_core PRIVATE JSON_NOEXCEPTION)
target_link_libraries(casevac_core PUBLIC casevac_flags casevac_eigen
                                   PRIVATE casevac_headers GLPK::glpk)
# The network's arithmetic is Eigen templates, an order of magnitude slower unoptimised: optimise
# those files in every build type, so that debug (sanitizer) builds run the learning tests in
# seconds. The sanitizers still instrument them and Eigen's range assertions stay on (no NDEBUG).
set_source_files_properties(casevac/adam.cpp casevac/dqn.cpp casevac/mlp.cpp casevac/replay.cpp
                            PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Debug>:-O2>")
