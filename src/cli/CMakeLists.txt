# One file per subcommand (cmd_*.cpp); each registers itself, so the object files are linked directly.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(batchnav main.cpp ${command_sources})
target_include_directories(batchnav PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(batchnav PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
foreach(lib batchnav_eval batchnav_gen batchnav_sim batchnav_llm batchnav_data batchnav_nav batchnav_render batchnav_scene
            batchnav_kernels batchnav_core)
  if(TARGET ${lib})
    target_link_libraries(batchnav PRIVATE ${lib})
  endif()
endforeach()
# `batchnav report` runs the Python package's report module (bindings/): the interpreter it was built for and the
# build tree's package folder.
if(DEFINED Python_EXECUTABLE)
  set(batchnav_report_python "${Python_EXECUTABLE}")
elseif(EXISTS /usr/bin/python3)
  set(batchnav_report_python /usr/bin/python3)
else()
  set(batchnav_report_python python3)
endif()
target_compile_definitions(batchnav PRIVATE BN_PYTHON_EXECUTABLE="${batchnav_report_python}"
                                            BN_PYTHON_PACKAGE_DIR="${CMAKE_BINARY_DIR}/python")
