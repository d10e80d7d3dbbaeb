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
