# libFuzzer targets (clang-14, AddressSanitizer + UndefinedBehaviorSanitizer): every parser of a
# file or text casevac reads. scripts/fuzz.sh TARGET SECONDS runs one; the ctest entries
# fuzz.<target> run each on a fixed set of inputs (100,000 from random seed 1; 1,500 for units,
# whose inputs are whole runs), so every run tries the same inputs. The seed corpora are
# tests/fuzz/corpus/<target>/ plus the assets fuzz.sh adds. Each target links only the library it
# reads with; the target `fuzzers` builds them all.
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
foreach(_target scenario network units manifest share)
  set(_runs 100000)
  if(_target STREQUAL "units")
    set(_runs 1500)
  endif()
  add_test(NAME fuzz.${_target}
           COMMAND bash "${CMAKE_SOURCE_DIR}/scripts/fuzz.sh" ${_target} --runs ${_runs})
  set_tests_properties(fuzz.${_target} PROPERTIES ENVIRONMENT "CASEVAC_FUZZ_BUILT=1" COST 15)
endforeach()
