# The `casevac` Python module (pybind11, numpy): the core as a library for agents written in
# Python. Built with the native presets that are not sanitized (an instrumented extension module
# would need the sanitizer runtime preloaded into Python); tests/python/ runs under ctest.
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy REQUIRED)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(casevac_python NO_EXTRAS casevac_python.cpp)
set_target_properties(casevac_python PROPERTIES OUTPUT_NAME casevac)
target_link_libraries(casevac_python PRIVATE casevac_core casevac_headers)
