# The Python package wpg (docs/python.md): the extension wpg._wpg, built with pybind11 for one
# interpreter, and wpg/__init__.py. The build tree's python/ directory is an importable package
# directory (the tests put it on PYTHONPATH); `cmake --install <build> --component python`
# installs the package into that interpreter's site directory.
#
# The interpreter is Python_EXECUTABLE. It defaults to /usr/bin/python3 where that exists (on
# Debian, the one python3-numpy installs into), not to the first python3 on PATH, which may be a
# pyenv or virtualenv one without numpy; pass -DPython_EXECUTABLE=... for another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter wpg is built for")
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)
execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE numpy_missing
                OUTPUT_QUIET ERROR_QUIET)
if(numpy_missing)
  message(FATAL_ERROR "WPG_BUILD_PYTHON: ${Python_EXECUTABLE} cannot import numpy; install "
                      "python3-numpy (bash scripts/setup.sh) or pass -DPython_EXECUTABLE=<a "
                      "python with numpy>")
endif()
execute_process(COMMAND ${Python_EXECUTABLE} -c "print(__import__('site').getsitepackages()[0])"
                OUTPUT_VARIABLE site_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
# Where `cmake --install <build> --component python` puts the package.
set(WPG_PYTHON_INSTALL_DIR "${site_dir}" CACHE PATH
    "Install directory of the wpg package (default: Python_EXECUTABLE's first site directory)")

# NO_EXTRAS: no LTO (it would double the compile time); visibility is set below.
pybind11_add_module(_wpg MODULE NO_EXTRAS wpg_python.cpp)
target_link_libraries(_wpg PRIVATE wpg::wpg wpg_warnings)
set_target_properties(_wpg PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/wpg)
configure_file(wpg/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/wpg/__init__.py COPYONLY)
set(WPG_PYTHON_PATH ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)

install(TARGETS _wpg LIBRARY DESTINATION ${WPG_PYTHON_INSTALL_DIR}/wpg COMPONENT python
        EXCLUDE_FROM_ALL)
install(FILES wpg/__init__.py DESTINATION ${WPG_PYTHON_INSTALL_DIR}/wpg COMPONENT python
        EXCLUDE_FROM_ALL)
