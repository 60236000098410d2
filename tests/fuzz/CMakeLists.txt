# libFuzzer targets (clang-14, AddressSanitizer + UndefinedBehaviorSanitizer): every parser of a
# file or text casevac reads. scripts/fuzz.sh TARGET SECONDS runs one; scripts/test.sh runs each
# briefly. The seed corpora are tests/fuzz/corpus/<target>/ plus the assets fuzz.sh adds. Each
# target links only the library it reads with, and the build preset `fuzz` builds only the
# target `fuzzers` (no test suites, no CLI executable, no benchmarks).
set(_libraries_scenario casevac_game)
set(_libraries_network casevac_learn)
set(_libraries_share casevac_session)
set(_libraries_units casevac_cli)
set(_libraries_manifest casevac_cli)
foreach(_target scenario network units manifest share)
  add_executable(fuzz_${_target} fuzz_${_target}.cpp)
  target_link_libraries(fuzz_${_target} PRIVATE ${_libraries_${_target}})
  target_link_options(fuzz_${_target} PRIVATE -fsanitize=fuzzer)
  list(APPEND _executables fuzz_${_target})
endforeach()
add_custom_target(fuzzers DEPENDS ${_executables})
