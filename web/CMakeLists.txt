# The browser build: the embind module (casevac.mjs + casevac.wasm) and the static page,
# assembled in build/<preset>/web/ so that directory can be served as it is.
set(CASEVAC_SITE_DIR "${CMAKE_BINARY_DIR}/web")

add_executable(casevac_web bindings.cpp)
set_target_properties(casevac_web PROPERTIES
  OUTPUT_NAME casevac SUFFIX ".mjs" RUNTIME_OUTPUT_DIRECTORY "${CASEVAC_SITE_DIR}")
target_link_libraries(casevac_web PRIVATE casevac_core casevac_headers)
target_link_options(casevac_web PRIVATE
  --bind -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createCasevac
  -sENVIRONMENT=web,worker,node -sALLOW_MEMORY_GROWTH=1 -sFILESYSTEM=0)

# Static files and the assets the page reads (scenarios, published figures).
file(GLOB _static CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/static/*")
file(GLOB _scenarios CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/assets/scenarios/*.json")
set(_outputs)
foreach(_file ${_static})
  get_filename_component(_name "${_file}" NAME)
  list(APPEND _outputs "${CASEVAC_SITE_DIR}/${_name}")
  add_custom_command(OUTPUT "${CASEVAC_SITE_DIR}/${_name}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${_file}" "${CASEVAC_SITE_DIR}/${_name}"
    DEPENDS "${_file}" VERBATIM)
endforeach()
foreach(_file ${_scenarios} "${CMAKE_SOURCE_DIR}/assets/paper-results.json")
  file(RELATIVE_PATH _relative "${CMAKE_SOURCE_DIR}" "${_file}")
  list(APPEND _outputs "${CASEVAC_SITE_DIR}/${_relative}")
  add_custom_command(OUTPUT "${CASEVAC_SITE_DIR}/${_relative}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${_file}" "${CASEVAC_SITE_DIR}/${_relative}"
    DEPENDS "${_file}" VERBATIM)
endforeach()
# uPlot (npm, package-lock.json) is served from the build: the page needs no CDN.
set(_uplot "${CMAKE_SOURCE_DIR}/node_modules/uplot/dist")
if(NOT EXISTS "${_uplot}/uPlot.iife.min.js")
  message(FATAL_ERROR "${_uplot}/uPlot.iife.min.js is missing: run scripts/setup.sh (npm ci)")
endif()
foreach(_name uPlot.iife.min.js uPlot.min.css)
  list(APPEND _outputs "${CASEVAC_SITE_DIR}/vendor/${_name}")
  add_custom_command(OUTPUT "${CASEVAC_SITE_DIR}/vendor/${_name}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${_uplot}/${_name}" "${CASEVAC_SITE_DIR}/vendor/${_name}"
    DEPENDS "${_uplot}/${_name}" VERBATIM)
endforeach()
add_custom_target(casevac_site ALL DEPENDS ${_outputs})
add_dependencies(casevac_web casevac_site)

# Report the bundle size (HTML + JS + CSS + wasm, vendor/ included) after every build of the
# module and of the static files.
add_custom_command(TARGET casevac_web POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DSITE=${CASEVAC_SITE_DIR} -P "${CMAKE_CURRENT_SOURCE_DIR}/bundle_size.cmake"
  VERBATIM)
