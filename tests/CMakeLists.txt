# Test suites. The doctest sources run natively under ctest and, compiled with emcc, under node;
# node:test covers the JavaScript surface of the WebAssembly module and, in chromium, the page.
set(_core_suites comparison conformance dqn environment exact game golden mip mlp online ordered replay rng
    route run_spec scenario session tabular vocabulary)
list(TRANSFORM _core_suites PREPEND core/test_ OUTPUT_VARIABLE _core_sources)
list(TRANSFORM _core_sources APPEND .cpp)
add_executable(casevac_tests main.cpp ${_core_sources})
target_include_directories(casevac_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(casevac_tests PRIVATE casevac_core casevac_headers)
target_compile_definitions(casevac_tests PRIVATE CASEVAC_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
# Precompiled once, not once per unity batch: what every test file includes. main.cpp defines
# doctest's implementation before including it, so it stays out of both.
target_precompile_headers(casevac_tests PRIVATE support.h <nlohmann/json.hpp>
                          <casevac/session/session.h>)
set_source_files_properties(main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON
                            SKIP_UNITY_BUILD_INCLUSION ON)

if(EMSCRIPTEN)
  target_compile_options(casevac_tests PRIVATE -fexceptions)
  # Linked at -O1: the release link's -O3 spends about 40 CPU-s in wasm-opt on a binary that
  # runs once per test run (the objects are still compiled at -O3, as the page's are).
  target_link_options(casevac_tests PRIVATE -O1 -fexceptions -sSINGLE_FILE=1 -sNODERAWFS=1
                      -sALLOW_MEMORY_GROWTH=1 -sEXIT_RUNTIME=1 -sENVIRONMENT=node)
  add_test(NAME core_tests_node COMMAND node "$<TARGET_FILE:casevac_tests>")
  set_tests_properties(core_tests_node PROPERTIES COST 60)
  add_test(NAME js_tests COMMAND node --test "${CMAKE_CURRENT_SOURCE_DIR}/js/")
  set_tests_properties(js_tests PROPERTIES ENVIRONMENT
    "CASEVAC_WEB_DIR=${CMAKE_BINARY_DIR}/web;CASEVAC_NATIVE_CLI=${CMAKE_SOURCE_DIR}/build/native-release/native/casevac;CASEVAC_ASSETS_DIR=${CMAKE_SOURCE_DIR}/assets")
  # The npm package (web/CMakeLists.txt stages it): packed, installed offline into a scratch
  # project, the README's example run there, and its TypeScript declarations against the module.
  add_test(NAME npm_package_tests COMMAND node --test "${CMAKE_CURRENT_SOURCE_DIR}/npm/")
  set_tests_properties(npm_package_tests PROPERTIES COST 20 ENVIRONMENT
    "CASEVAC_NPM_DIR=${CMAKE_BINARY_DIR}/npm;CASEVAC_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  # The page in headless Debian chromium (playwright-core from node_modules, scripts/setup.sh);
  # screenshots of each method go to build/wasm-release/test-output/.
  add_test(NAME browser_tests COMMAND node --test "${CMAKE_CURRENT_SOURCE_DIR}/web/")
  set_tests_properties(browser_tests PROPERTIES TIMEOUT 300 COST 80 ENVIRONMENT
    "CASEVAC_WEB_DIR=${CMAKE_BINARY_DIR}/web;CASEVAC_TEST_OUTPUT=${CMAKE_BINARY_DIR}/test-output;CASEVAC_CHROMIUM=/usr/bin/chromium;CASEVAC_NATIVE_CLI=${CMAKE_SOURCE_DIR}/build/native-release/native/casevac;CASEVAC_ASSETS_DIR=${CMAKE_SOURCE_DIR}/assets")
else()
  target_link_libraries(casevac_tests PRIVATE Threads::Threads)
  # One ctest entry per source file, so `ctest -j` spreads the suites over the cores.
  foreach(_suite ${_core_suites})
    add_test(NAME core_tests.${_suite} COMMAND casevac_tests "--source-file=*test_${_suite}.cpp")
  endforeach()
  # ctest starts the costliest tests first (COST: about their seconds in the slower native build), so
  # that no long test starts last and leaves a core idle; a clean clone has no timings to go on.
  set_tests_properties(core_tests.conformance PROPERTIES COST 50)
  set_tests_properties(core_tests.online PROPERTIES COST 35)
  set_tests_properties(core_tests.session PROPERTIES COST 32)
  set_tests_properties(core_tests.dqn PROPERTIES COST 20)
  set_tests_properties(core_tests.exact PROPERTIES COST 5)
  add_subdirectory(cli)
  # The robustness probe's quick mode (tests/robustness/README.md): hostile scenarios, flags,
  # output paths, kills and corrupt run directories, each category's counts asserted zero. The
  # release build only (the sanitizer build runs the fuzz targets and the CLI suites instead).
  if(NOT CASEVAC_SANITIZE)
    find_package(Python3 COMPONENTS Interpreter REQUIRED)
    add_test(NAME robustness_tests
      COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/robustness/robustness.py"
              --casevac "$<TARGET_FILE:casevac>" --assets "${CMAKE_SOURCE_DIR}/assets" --jobs 2)
    set_tests_properties(robustness_tests PROPERTIES COST 60 TIMEOUT 900)
    # Every C++ file is formatted as .clang-format says (clang-format-14 --dry-run -Werror).
    add_test(NAME format_tests
      COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/format/format_test.sh" "${CMAKE_SOURCE_DIR}")
    # Every relative link of README.md and docs/ names a file of the repository.
    add_test(NAME docs_tests
      COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/docs/links.py" "${CMAKE_SOURCE_DIR}")
    # The Python module against the command line (unittest; python/ builds the module).
    add_test(NAME python_tests
      COMMAND "${Python3_EXECUTABLE}" -m unittest discover -s "${CMAKE_CURRENT_SOURCE_DIR}/python" -v)
    set_tests_properties(python_tests PROPERTIES COST 10 ENVIRONMENT
      "PYTHONPATH=$<TARGET_FILE_DIR:casevac_python>;CASEVAC_CLI=$<TARGET_FILE:casevac>;CASEVAC_ASSETS_DIR=${CMAKE_SOURCE_DIR}/assets")
    # The installed C++ package (core/CMakeLists.txt) through examples/consumer/, a project of
    # its own, built against a fresh install.
    add_test(NAME package_consumer_test
      COMMAND "${CMAKE_COMMAND}" "-DBUILD_DIR=${CMAKE_BINARY_DIR}" "-DSOURCE_DIR=${CMAKE_SOURCE_DIR}"
              "-DWORK=${CMAKE_BINARY_DIR}/package-test" "-DCXX=${CMAKE_CXX_COMPILER}"
              -P "${CMAKE_CURRENT_SOURCE_DIR}/package/consumer_test.cmake")
    set_tests_properties(package_consumer_test PROPERTIES COST 10)
  endif()
  add_test(NAME layering_tests COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh" "${CMAKE_SOURCE_DIR}")
endif()
