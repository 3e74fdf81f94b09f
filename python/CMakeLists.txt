# The Python module (issue 13): `import strata` from build/python/, or from
# the interpreter's module path after `cmake --install`. Built against
# Debian's /usr/bin/python3 (the python3 first on PATH may be another one,
# without numpy); -DPython_EXECUTABLE=... picks another interpreter.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(WARNING "strata: Python bindings not built (need python3-dev and pybind11-dev; scripts/setup installs them)")
  return()
endif()

set(STRATA_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/strata)
# NO_EXTRAS: no LTO (a slow link for nothing; the work is in the static libraries).
pybind11_add_module(strata_python MODULE NO_EXTRAS bindings.cpp)
set_target_properties(strata_python PROPERTIES OUTPUT_NAME _strata LIBRARY_OUTPUT_DIRECTORY ${STRATA_PYTHON_DIR}
                      CXX_STANDARD ${STRATA_SOURCE_STANDARD} CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_link_libraries(strata_python PRIVATE strata_core strata_preview TBB::tbb)
target_compile_options(strata_python PRIVATE -Wall -Wextra)

# The package's pure-Python part, copied next to the module at build time;
# the slice plot is scripts/plot_slice.py's, so the CLI and Python draw alike.
set(STRATA_PY_FILES ${CMAKE_CURRENT_SOURCE_DIR}/strata/__init__.py ${CMAKE_CURRENT_SOURCE_DIR}/strata/py.typed)
add_custom_command(
  OUTPUT ${STRATA_PYTHON_DIR}/__init__.py ${STRATA_PYTHON_DIR}/py.typed ${STRATA_PYTHON_DIR}/_plot_slice.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${STRATA_PYTHON_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy ${STRATA_PY_FILES} ${STRATA_PYTHON_DIR}/
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/scripts/plot_slice.py ${STRATA_PYTHON_DIR}/_plot_slice.py
  DEPENDS ${STRATA_PY_FILES} ${PROJECT_SOURCE_DIR}/scripts/plot_slice.py
  COMMENT "strata: Python package files")
add_custom_target(strata_python_files ALL DEPENDS ${STRATA_PYTHON_DIR}/__init__.py ${STRATA_PYTHON_DIR}/_plot_slice.py)
add_dependencies(strata_python strata_python_files)

if(STRATA_INSTALL)
  # Relative to the prefix: Debian's interpreter reads
  # <prefix>/lib/python3.X/dist-packages for prefix /usr/local (and /usr).
  if(NOT STRATA_PYTHON_INSTALL_DIR)
    execute_process(COMMAND ${Python_EXECUTABLE} -c
                    "import sys, os; d='dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages'; print(f'lib/python{sys.version_info[0]}.{sys.version_info[1]}/{d}')"
                    OUTPUT_VARIABLE STRATA_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(STRATA_PYTHON_INSTALL_DIR ${STRATA_PYTHON_INSTALL_DIR} CACHE STRING "Where cmake --install puts the strata package, relative to the prefix")
  endif()
  install(TARGETS strata_python LIBRARY DESTINATION ${STRATA_PYTHON_INSTALL_DIR}/strata)
  install(FILES ${STRATA_PYTHON_DIR}/__init__.py ${STRATA_PYTHON_DIR}/py.typed ${STRATA_PYTHON_DIR}/_plot_slice.py
          DESTINATION ${STRATA_PYTHON_INSTALL_DIR}/strata)
endif()
set(STRATA_PYTHON_BUILT ON PARENT_SCOPE)
set(STRATA_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
