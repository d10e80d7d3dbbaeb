# The layer guard (tools/check_layers.py): layer_guard checks this tree, layer_guard_tests the script itself on
# small hand-made trees. Both need only Python 3 (and pytest, which tools/test.sh's Python tests use too).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python COMPONENTS Interpreter)
if(NOT Python_Interpreter_FOUND)
  message(STATUS "batchnav: no Python interpreter; the layer guard tests are not added")
  return()
endif()
add_test(NAME layer_guard COMMAND ${Python_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/check_layers.py ${CMAKE_SOURCE_DIR})
add_test(NAME layer_guard_tests
         COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_check_layers.py)
# The format guard: every C++ file as clang-format-14 formats it (tools/check_format.sh).
add_test(NAME format_check COMMAND ${CMAKE_SOURCE_DIR}/tools/check_format.sh ${CMAKE_SOURCE_DIR})
