# The Python package offdyn (docs/python.md): the extension offdyn._core
# (pybind11, Debian's pybind11-dev) on the same engine libraries as the CLI,
# and the pure-Python API around it. Optional: without pybind11 or the
# Python headers the rest of the build goes on without it.
#
# Build tree: build/python/offdyn/ is the importable package
# (PYTHONPATH=build/python). Install: `cmake --install build --component python`
# puts it, with the engine library and the offdyn program it uses for
# sweeps, into OFFDYN_PYTHON_INSTALL_DIR (Debian's dist-packages under the
# install prefix, on sys.path for the prefix /usr/local).

# An ASan-built extension cannot be loaded by an interpreter without ASan
# (scripts/sanitize.sh): the sanitized build leaves the package out.
if(OFFDYN_SANITIZE)
  message(STATUS "offdyn: OFFDYN_SANITIZE: the Python module is not built")
  return()
endif()

# The interpreter of post/ (/usr/bin/python3 first: Debian's, with numpy).
if(OFFDYN_PYTHON AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE ${OFFDYN_PYTHON})
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "offdyn: pybind11 or the Python headers not found: the Python module is not built")
  return()
endif()
message(STATUS "offdyn: Python module for ${Python_EXECUTABLE} (pybind11 ${pybind11_VERSION})")

set(pkg_dir ${CMAKE_CURRENT_BINARY_DIR}/offdyn)
# NO_EXTRAS: no link-time optimisation (a slow link of the whole engine for no measured gain).
pybind11_add_module(offdyn_python NO_EXTRAS src/core.cpp src/convert.cpp)
target_link_libraries(offdyn_python PRIVATE offdyn_builtin)
set_target_properties(offdyn_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${pkg_dir}
  INSTALL_RPATH "$ORIGIN")

# The pure-Python files, copied into the package at build time.
set(py_files __init__.py _api.py _result.py _errors.py _sweep.py __init__.pyi py.typed)
set(copied)
foreach(f ${py_files})
  add_custom_command(OUTPUT ${pkg_dir}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/offdyn/${f} ${pkg_dir}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/offdyn/${f})
  list(APPEND copied ${pkg_dir}/${f})
endforeach()
add_custom_target(offdyn_python_files ALL DEPENDS ${copied})
add_dependencies(offdyn_python offdyn_python_files offdyn)
# Where offdyn.sweep finds the program: the build tree's, or the installed copy beside the package.
file(GENERATE OUTPUT ${pkg_dir}/_build_info.py CONTENT "OFFDYN_EXE = \"$<TARGET_FILE:offdyn>\"\n")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/install/_build_info.py CONTENT "OFFDYN_EXE = None\n")

# Install into site-packages (Debian 12 has no scikit-build-core, so no pip build).
# Debian: /usr/local/lib/python3.11/dist-packages, on sys.path; as a path under the prefix.
if(NOT OFFDYN_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
    OUTPUT_VARIABLE site_abs OUTPUT_STRIP_TRAILING_WHITESPACE)
  string(FIND "${site_abs}" "${CMAKE_INSTALL_PREFIX}/" at)
  if(at EQUAL 0)
    file(RELATIVE_PATH site_rel "${CMAKE_INSTALL_PREFIX}" "${site_abs}")
  else()  # an interpreter of another prefix: the plain layout (then on PYTHONPATH)
    set(site_rel "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages")
  endif()
  set(OFFDYN_PYTHON_INSTALL_DIR "${site_rel}" CACHE STRING "site-packages folder of the Python package (relative: under the prefix)")
endif()
set(dest ${OFFDYN_PYTHON_INSTALL_DIR}/offdyn)
install(TARGETS offdyn_python LIBRARY DESTINATION ${dest} COMPONENT python)
install(TARGETS offdyn_engine LIBRARY DESTINATION ${dest} COMPONENT python)
foreach(f ${py_files})
  install(FILES offdyn/${f} DESTINATION ${dest} COMPONENT python)
endforeach()
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/install/_build_info.py DESTINATION ${dest} COMPONENT python)
# The program for offdyn.sweep, beside the package, finding the engine library one folder up.
set_property(TARGET offdyn APPEND PROPERTY INSTALL_RPATH "$ORIGIN/..")
install(TARGETS offdyn RUNTIME DESTINATION ${dest}/bin COMPONENT python)

# The pytest tests (python/tests), from ctest and so from .ci/run.
if(OFFDYN_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy, pandas"
                  RESULT_VARIABLE py_test_deps OUTPUT_QUIET ERROR_QUIET)
  if(py_test_deps EQUAL 0)
    enable_testing()  # this folder is added before the top level enables testing
    add_test(NAME python.pytest
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider python/tests
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.pytest PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};OFFDYN_EXE=$<TARGET_FILE:offdyn>;PYTHONDONTWRITEBYTECODE=1")
  else()
    message(STATUS "offdyn: python3-pytest, python3-numpy or python3-pandas missing: no pytest entry in ctest")
  endif()
endif()
