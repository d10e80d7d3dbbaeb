# Modules in dependency order; each folder owns one library target (batchnav_<folder>).
foreach(module core perception scene render nav data llm sim gen eval cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
