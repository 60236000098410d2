# The portable core, one static library per room (standard library, Eigen and GLPK only;
# nlohmann-json privately, header-only, to read and write JSON). No I/O by path, no clock, no
# printing. The rooms depend one way, and their link lines say so:
#   game     the rules, scenarios, the exact model, the Method interface and episode loop
#   learn    tabular Q-learning and the DQN (on game)
#   plan     the online MIP planner with GLPK, and the exact optimum as a player (on game)
#   methods  the method registry, the run request, one adaptor per method, the units' vocabulary
#            and the comparison's rows (on learn and plan)
#   session  the page's interactive Session and its share links (on methods)
# learn and plan never include each other (tests/layering_test.sh checks the includes).
include(GNUInstallDirs)  # CMAKE_INSTALL_INCLUDEDIR and LIBDIR, for the package below
add_library(casevac_game STATIC
  casevac/game/check.cpp
  casevac/game/exact.cpp
  casevac/game/game.cpp
  casevac/game/generate.cpp
  casevac/game/grid.cpp
  casevac/game/input_limits.cpp
  casevac/game/method.cpp
  casevac/game/policy_file.cpp
  casevac/game/result.cpp
  casevac/game/rng.cpp
  casevac/game/route.cpp
  casevac/game/scenario.cpp
  casevac/game/scenario_json.cpp
  casevac/game/strict_json.cpp
)
add_library(casevac_learn STATIC
  casevac/learn/adam.cpp
  casevac/learn/dqn.cpp
  casevac/learn/mlp.cpp
  casevac/learn/mlp_double.cpp
  casevac/learn/mlp_float.cpp
  casevac/learn/replay.cpp
  casevac/learn/tabular.cpp
)
add_library(casevac_plan STATIC
  casevac/plan/glpk_solver.cpp
  casevac/plan/mip.cpp
  casevac/plan/online.cpp
  casevac/plan/online_estimate.cpp
  casevac/plan/online_model.cpp
  casevac/plan/online_order.cpp
  casevac/plan/online_walks.cpp
  casevac/plan/ordered_walks.cpp
  casevac/plan/optimal_method.cpp
)
add_library(casevac_methods STATIC
  casevac/methods/comparison.cpp
  casevac/methods/dqn_method.cpp
  casevac/methods/environment.cpp
  casevac/methods/json_forms.cpp
  casevac/methods/manual_method.cpp
  casevac/methods/method_adaptor.cpp
  casevac/methods/online_method.cpp
  casevac/methods/optimum_method.cpp
  casevac/methods/registry.cpp
  casevac/methods/run_spec.cpp
  casevac/methods/tabular_method.cpp
  casevac/methods/unit.cpp
)
add_library(casevac_session STATIC
  casevac/session/session.cpp
  casevac/session/share.cpp
)
# The warning flags and the header-only libraries are the build's own: an installed core's
# consumers (casevacConfig.cmake, below) get the headers and Eigen, not our warnings.
foreach(_room game learn plan methods session)
  target_include_directories(casevac_${_room} PUBLIC
    "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>" "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  target_compile_definitions(casevac_${_room} PRIVATE JSON_NOEXCEPTION)
  target_link_libraries(casevac_${_room} PUBLIC $<BUILD_INTERFACE:casevac_flags> casevac_eigen
                        PRIVATE $<BUILD_INTERFACE:casevac_headers>)
  set_target_properties(casevac_${_room} PROPERTIES EXPORT_NAME ${_room})
endforeach()
target_link_libraries(casevac_learn PUBLIC casevac_game)
target_link_libraries(casevac_plan PUBLIC casevac_game PRIVATE GLPK::glpk)
target_link_libraries(casevac_methods PUBLIC casevac_learn casevac_plan)
target_link_libraries(casevac_session PUBLIC casevac_methods)
target_precompile_headers(casevac_methods PRIVATE <nlohmann/json.hpp>
                          <casevac/methods/method_adaptor.h>)
# What the front ends link: the whole core.
add_library(casevac_core INTERFACE)
target_link_libraries(casevac_core INTERFACE casevac_session)
set_target_properties(casevac_core PROPERTIES EXPORT_NAME core)
# The network's arithmetic is Eigen templates, an order of magnitude slower unoptimised: optimise
# those files in every build type, so that debug (sanitizer) builds run the learning tests in
# seconds. The sanitizers still instrument them and Eigen's range assertions stay on (no NDEBUG).
set_source_files_properties(casevac/learn/adam.cpp casevac/learn/dqn.cpp casevac/learn/mlp.cpp
                            casevac/learn/mlp_double.cpp casevac/learn/mlp_float.cpp
                            casevac/learn/replay.cpp
                            PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Debug>:-O2>")

# The installed package (native builds): `cmake --install <build> --prefix P` puts the headers in
# P/include/casevac/, the five static libraries in P/lib/ and casevacConfig.cmake (with its
# version file and FindGLPK.cmake) in P/lib/cmake/casevac/, so that a CMake project's
# find_package(casevac) gives it casevac::core. examples/consumer/ is such a project
# (tests/CMakeLists.txt builds it against a fresh install). Not for the sanitized build, whose
# libraries would need the sanitizers' flags and runtime in every consumer.
if(NOT EMSCRIPTEN AND NOT CASEVAC_SANITIZE)
  include(CMakePackageConfigHelpers)
  set(_package_dir "${CMAKE_INSTALL_LIBDIR}/cmake/casevac")
  set_target_properties(casevac_eigen PROPERTIES EXPORT_NAME eigen)
  install(TARGETS casevac_game casevac_learn casevac_plan casevac_methods casevac_session
                  casevac_core casevac_eigen
          EXPORT casevacTargets ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
  install(DIRECTORY casevac DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" FILES_MATCHING PATTERN "*.h")
  install(EXPORT casevacTargets NAMESPACE casevac:: DESTINATION "${_package_dir}")
  configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/casevacConfig.cmake.in"
    "${CMAKE_CURRENT_BINARY_DIR}/casevacConfig.cmake" INSTALL_DESTINATION "${_package_dir}")
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/casevacConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/casevacConfig.cmake"
                "${CMAKE_CURRENT_BINARY_DIR}/casevacConfigVersion.cmake"
                "${PROJECT_SOURCE_DIR}/cmake/modules/FindGLPK.cmake"
          DESTINATION "${_package_dir}")
endif()
