# The Python module `talon` (pybind11): build/python/talon/ holds __init__.py and the
# extension _talon, so `PYTHONPATH=build/python` makes `import talon` work from the build tree.
# It is built for Debian's interpreter (/usr/bin/python3), whose numpy the module uses.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

set(TALON_PYTHON_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
# NO_EXTRAS: no LTO (the libraries it links are not LTO objects; it only made the link slow).
pybind11_add_module(talon_python MODULE NO_EXTRAS talon_module.cc)
set_target_properties(talon_python PROPERTIES
  OUTPUT_NAME _talon
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/talon)
target_link_libraries(talon_python PRIVATE talon::planner talon::deploy talon::critic talon::sim talon::mission
                      talon::learn)
# __init__.py knows where its data is: the source tree here, the installed share/talon (as a
# path relative to the installed module) in the install tree.
set(TALON_PY_DATA_DIR_EXPR "r'${PROJECT_SOURCE_DIR}'")
configure_file(talon/__init__.py.in ${CMAKE_BINARY_DIR}/python/talon/__init__.py @ONLY)
file(RELATIVE_PATH talon_py_to_data /${TALON_INSTALL_PYTHONDIR}/talon /${TALON_INSTALL_DATA})
set(TALON_PY_DATA_DIR_EXPR "_os.path.join(_os.path.dirname(__file__), r'${talon_py_to_data}')")
configure_file(talon/__init__.py.in ${CMAKE_BINARY_DIR}/python-install/talon/__init__.py @ONLY)

install(TARGETS talon_python LIBRARY DESTINATION ${TALON_INSTALL_PYTHONDIR}/talon)
install(FILES ${CMAKE_BINARY_DIR}/python-install/talon/__init__.py
        DESTINATION ${TALON_INSTALL_PYTHONDIR}/talon)
