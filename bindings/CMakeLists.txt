# The Python package `batchnav`: the pybind11 extension `batchnav._batchnav` (a thin wrapper over
# src/eval/batch_env.h) plus the pure-Python parts in bindings/batchnav/. The build puts the whole package into
# ${CMAKE_BINARY_DIR}/python/batchnav, so `PYTHONPATH=build/python python3 -c "import batchnav"` works without an
# install; `cmake --install build` copies it into the interpreter's site-packages.
#
# Use Debian's interpreter (tools/setup.sh passes -DPython_EXECUTABLE=/usr/bin/python3): the pyenv `python3` on
# PATH may lack numpy, and the module only loads into the interpreter it was built for.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python COMPONENTS Interpreter Development.Module)
if(NOT Python_FOUND)
  message(STATUS "batchnav: Python development files not found; the Python module is not built")
  return()
endif()
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
  message(STATUS "batchnav: pybind11 not found (Debian: pybind11-dev); the Python module is not built")
  return()
endif()
if(NOT TARGET batchnav_eval)
  message(STATUS "batchnav: batchnav_eval is not available; the Python module is not built")
  return()
endif()

set(BATCHNAV_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/batchnav)

pybind11_add_module(_batchnav module.cpp)
target_link_libraries(_batchnav PRIVATE batchnav_eval batchnav_gen)
target_include_directories(_batchnav PRIVATE ${CMAKE_SOURCE_DIR})
set_target_properties(_batchnav PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${BATCHNAV_PYTHON_DIR})

# The pure-Python modules are copied beside the extension (re-copied whenever one changes).
file(GLOB batchnav_py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/batchnav/*.py)
foreach(source ${batchnav_py_sources})
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${BATCHNAV_PYTHON_DIR}/${name} COPYONLY)
endforeach()

# Install into the interpreter's own site-packages (Debian: /usr/local/lib/python3.X/dist-packages), which is
# on sys.path; override with -DBATCHNAV_PYTHON_INSTALL_DIR=... (an absolute path, independent of --prefix).
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_paths()['platlib'])"
                OUTPUT_VARIABLE batchnav_platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
set(BATCHNAV_PYTHON_INSTALL_DIR "${batchnav_platlib}" CACHE PATH "where cmake --install puts the batchnav package")
install(TARGETS _batchnav LIBRARY DESTINATION ${BATCHNAV_PYTHON_INSTALL_DIR}/batchnav COMPONENT python)
install(FILES ${batchnav_py_sources} DESTINATION ${BATCHNAV_PYTHON_INSTALL_DIR}/batchnav COMPONENT python)
