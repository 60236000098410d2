# casevac_core: the portable library (standard library, Eigen and GLPK only; nlohmann-json
# privately, header-only, to read scenario files). No I/O by path, no clock, no printing.
add_library(casevac_core STATIC
  casevac/check.cpp
  casevac/exact.cpp
  casevac/game.cpp
  casevac/glpk_solver.cpp
  casevac/grid.cpp
  casevac/method.cpp
  casevac/mip.cpp
  casevac/online.cpp
  casevac/online_estimate.cpp
  casevac/online_model.cpp
  casevac/optimal_method.cpp
  casevac/rng.cpp
  casevac/scenario.cpp
  casevac/scenario_json.cpp
  casevac/session.cpp
  casevac/tabular.cpp
)
target_include_directories(casevac_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(casevac_core PRIVATE JSON_NOEXCEPTION)
target_link_libraries(casevac_core PUBLIC casevac_flags PRIVATE casevac_headers GLPK::glpk)
