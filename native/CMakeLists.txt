# The casevac command line (CLI11) and its benchmark, a folder per concern:
#   cli/        main, the app and one file per subcommand (flags read strictly)
#   io/         errors and exit codes, files (bounded reads, atomic result files), standard
#               streams, the machine and build, scenario files, text
#   replicate/  engine/ (tables' model, plan, units.jsonl, run directory, manifest, executor),
#               tables/ (the paper's tables and the comparison), report/ (text, Markdown, HTML)
#   bench/      casevac-bench
find_package(Git QUIET)
set(CASEVAC_GIT_REVISION "unknown")
if(GIT_FOUND)
  execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --short HEAD
                  WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}" OUTPUT_VARIABLE _rev
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rev_status)
  if(_rev_status EQUAL 0 AND _rev)
    set(CASEVAC_GIT_REVISION "${_rev}")
  endif()
  # Every commit or checkout appends to HEAD's reflog: configure again then, so that reports name
  # the revision they ran (a loose branch file may not exist in a fresh clone).
  execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --git-path logs/HEAD
                  WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}" OUTPUT_VARIABLE _reflog
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_reflog AND NOT IS_ABSOLUTE "${_reflog}")
    set(_reflog "${CMAKE_SOURCE_DIR}/${_reflog}")
  endif()
  if(_reflog AND EXISTS "${_reflog}")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_reflog}")
  endif()
endif()
configure_file(build_info.h.in "${CMAKE_CURRENT_BINARY_DIR}/build_info.h" @ONLY)

add_library(casevac_cli STATIC
  cli/app.cpp
  cli/compare_command.cpp
  cli/flags.cpp
  cli/merge_command.cpp
  cli/optimum_command.cpp
  cli/replicate_command.cpp
  cli/report_command.cpp
  cli/run_command.cpp
  cli/score_command.cpp
  cli/table_run.cpp
  io/errors.cpp
  io/files.cpp
  io/machine.cpp
  io/scenario_files.cpp
  io/standard_streams.cpp
  io/text.cpp
  replicate/engine/executor.cpp
  replicate/engine/manifest.cpp
  replicate/engine/method_column.cpp
  replicate/engine/plan.cpp
  replicate/engine/run_directory.cpp
  replicate/engine/units_file.cpp
  replicate/report/render.cpp
  replicate/report/report.cpp
  replicate/tables/published.cpp
  replicate/tables/summary.cpp
  replicate/tables/table_compare.cpp
  replicate/tables/table_dqn.cpp
  replicate/tables/table_online.cpp
  replicate/tables/table_tabular.cpp
  replicate/tables/tables.cpp
)
target_include_directories(casevac_cli PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}")
target_compile_definitions(casevac_cli PRIVATE CASEVAC_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
target_link_libraries(casevac_cli PUBLIC casevac_core casevac_headers CLI11::CLI11 Threads::Threads)
# CLI11 (header-only, about 7 s of parsing in each translation unit), json and the registry,
# precompiled once for the command line's unity batches.
target_precompile_headers(casevac_cli PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp>
                          <casevac/methods/registry.h>)
# The two files that include build_info.h, which every commit rewrites (the git revision), are
# compiled on their own: a commit then recompiles them, not the unity batches they would join
# (which took 54-59 s before scripts/run.sh could serve again).
set_source_files_properties(io/machine.cpp replicate/engine/manifest.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

add_executable(casevac cli/main.cpp)
target_link_libraries(casevac PRIVATE casevac_cli)

# The benchmark measures release builds only; the sanitizer build skips it.
if(NOT CASEVAC_SANITIZE)
  add_executable(casevac-bench bench/bench_main.cpp bench/bench_dqn.cpp bench/bench_exact.cpp
    bench/bench_online.cpp bench/bench_scale.cpp bench/bench_tabular.cpp)
  target_compile_definitions(casevac-bench PRIVATE CASEVAC_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
  target_link_libraries(casevac-bench PRIVATE casevac_cli)
endif()
