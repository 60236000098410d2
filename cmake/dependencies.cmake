# Third-party dependencies, all from Debian's packages (scripts/setup.sh installs them).
# casevac_eigen is part of the core's public interface (the network's headers use Eigen types);
# casevac_headers adds the header-only libraries that only .cpp files and tests use.
# Native builds use the system packages directly. Emscripten's sysroot does not see /usr/include,
# so the header-only libraries are exposed to it through a directory of symlinks, and GLPK is
# compiled from its Debian source package with emcc (a normal target: rebuilds reuse it).

find_package(Threads)

if(EMSCRIPTEN)
  set(_sysinc "${CMAKE_BINARY_DIR}/sysinclude")
  file(MAKE_DIRECTORY "${_sysinc}")
  foreach(_dir nlohmann doctest)
    if(NOT EXISTS "/usr/include/${_dir}")
      message(FATAL_ERROR "/usr/include/${_dir} is missing: run scripts/setup.sh")
    endif()
    file(CREATE_LINK "/usr/include/${_dir}" "${_sysinc}/${_dir}" SYMBOLIC)
  endforeach()
  add_library(casevac_eigen INTERFACE)
  target_include_directories(casevac_eigen SYSTEM INTERFACE /usr/include/eigen3)
  add_library(casevac_headers INTERFACE)
  target_include_directories(casevac_headers SYSTEM INTERFACE "${_sysinc}")
  target_link_libraries(casevac_headers INTERFACE casevac_eigen)

  if(NOT EXISTS "${CASEVAC_GLPK_SOURCE_DIR}/src/glpk.h")
    message(FATAL_ERROR "GLPK sources not found in ${CASEVAC_GLPK_SOURCE_DIR}: run scripts/setup.sh")
  endif()
  file(GLOB_RECURSE _glpk_sources CONFIGURE_DEPENDS "${CASEVAC_GLPK_SOURCE_DIR}/src/*.c")
  # proxy/main.c is a test driver with a main() (not in GLPK's Makefile.am): left in, it becomes
  # the entry point of every module that links GLPK but has no main of its own (the web module).
  list(FILTER _glpk_sources EXCLUDE REGEX "/src/proxy/main\\.c$")
  list(SORT _glpk_sources)
  file(GLOB _glpk_dirs LIST_DIRECTORIES true "${CASEVAC_GLPK_SOURCE_DIR}/src/*")
  list(FILTER _glpk_dirs EXCLUDE REGEX "\\.[a-zA-Z]+$")
  # Without config.h GLPK's clock falls back to time(), whole seconds; gettimeofday gives the
  # millisecond clock its time limits and our solve timings need.
  set(_glpk_flags ${CMAKE_C_FLAGS_RELEASE} -O2 -w -DHAVE_SYS_TIME_H -DHAVE_GETTIMEOFDAY
      "-I${CASEVAC_GLPK_SOURCE_DIR}/src")
  separate_arguments(_glpk_flags)
  foreach(_dir ${_glpk_dirs})
    list(APPEND _glpk_flags "-I${_dir}")
  endforeach()
  # The 191 files go to emcc in two calls (one per core) rather than one call each: every call of
  # Debian's emcc starts Python, about half a second, which is more than most of these files
  # take to compile (measured: GLPK took 195 CPU-s one file per call; ten of its files took
  # 8.0 s one by one and 2.6 s in one call). emcc -c names each object after its source (the
  # basenames are unique).
  list(LENGTH _glpk_sources _count)
  math(EXPR _half "${_count} / 2")
  list(SUBLIST _glpk_sources 0 ${_half} _glpk_part0)
  list(SUBLIST _glpk_sources ${_half} -1 _glpk_part1)
  set(_glpk_objects)
  foreach(_part 0 1)
    set(_dir "${CMAKE_BINARY_DIR}/glpk-objects/${_part}")
    file(MAKE_DIRECTORY "${_dir}")
    set(_objects)
    foreach(_source ${_glpk_part${_part}})
      get_filename_component(_name "${_source}" NAME_WE)
      list(APPEND _objects "${_dir}/${_name}.o")
    endforeach()
    add_custom_command(OUTPUT ${_objects}
      COMMAND "${CMAKE_C_COMPILER}" ${_glpk_flags} -c ${_glpk_part${_part}}
      WORKING_DIRECTORY "${_dir}" DEPENDS ${_glpk_part${_part}}
      COMMENT "Compiling GLPK for WebAssembly (part ${_part} of 2)" VERBATIM)
    list(APPEND _glpk_objects ${_objects})
  endforeach()
  add_library(glpk STATIC ${_glpk_objects})
  set_target_properties(glpk PROPERTIES LINKER_LANGUAGE C)
  target_include_directories(glpk SYSTEM INTERFACE "${CASEVAC_GLPK_SOURCE_DIR}/src")
  add_library(GLPK::glpk ALIAS glpk)
else()
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(doctest REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  add_library(casevac_eigen INTERFACE)
  target_link_libraries(casevac_eigen INTERFACE Eigen3::Eigen)
  add_library(casevac_headers INTERFACE)
  target_link_libraries(casevac_headers INTERFACE nlohmann_json::nlohmann_json casevac_eigen)

  list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_LIST_DIR}/modules")
  find_package(GLPK REQUIRED)  # cmake/modules/FindGLPK.cmake
endif()
