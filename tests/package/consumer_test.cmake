# The installed C++ package as a consumer sees it: installs the build into a fresh prefix,
# configures and builds examples/consumer/ (find_package(casevac)) against it with Ninja, runs it
# on paper-5x5 and checks that it prints the exact optimum, 294, and wins its game with it.
# cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK=... -DCXX=... -P consumer_test.cmake
file(REMOVE_RECURSE "${WORK}")
set(_prefix "${WORK}/prefix")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE _status OUTPUT_VARIABLE _out ERROR_VARIABLE _out)
  if(NOT _status EQUAL 0)
    message(FATAL_ERROR "failed (${_status}): ${ARGN}\n${_out}")
  endif()
  set(_out "${_out}" PARENT_SCOPE)
endfunction()
run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${_prefix}")
foreach(_file lib/cmake/casevac/casevacConfig.cmake lib/cmake/casevac/casevacConfigVersion.cmake
              include/casevac/game/exact.h lib/libcasevac_game.a lib/libcasevac_session.a)
  if(NOT EXISTS "${_prefix}/${_file}")
    message(FATAL_ERROR "the install has no ${_file}")
  endif()
endforeach()
run("${CMAKE_COMMAND}" -G Ninja -S "${SOURCE_DIR}/examples/consumer" -B "${WORK}/build"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_PREFIX_PATH=${_prefix}")
run("${CMAKE_COMMAND}" --build "${WORK}/build")
run("${WORK}/build/optimum" "${SOURCE_DIR}/assets/scenarios/paper-5x5.json")
message("${_out}")
foreach(_expected "paper-5x5: optimum 294 over 400 states, success probability 1"
                  "one game with the optimal policy: success, score 294")
  string(FIND "${_out}" "${_expected}" _at)
  if(_at EQUAL -1)
    message(FATAL_ERROR "the consumer's output lacks '${_expected}'")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK}")
