# Prints the page's bundle size: every .html, .js, .mjs, .css and .wasm file in SITE and
# SITE/vendor (the scenario and results JSON are data, not bundle).
file(GLOB _files "${SITE}/*.html" "${SITE}/*.js" "${SITE}/*.mjs" "${SITE}/*.css" "${SITE}/*.wasm"
     "${SITE}/vendor/*.js" "${SITE}/vendor/*.css")
set(_total 0)
foreach(_file ${_files})
  file(SIZE "${_file}" _size)
  math(EXPR _total "${_total} + ${_size}")
endforeach()
math(EXPR _kib "${_total} / 1024")
message(STATUS "casevac web bundle (HTML + JS + CSS + wasm): ${_total} bytes (${_kib} KiB)")
