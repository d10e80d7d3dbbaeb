bn_add_library(batchnav_render
  SOURCES renderer.cpp headlight.cpp test_scenes.cpp
  PUBLIC_LIBS batchnav_scene batchnav_core
  PRIVATE_LIBS embree)
# The packet lanes' shading: sqrt never sets errno there (its argument is a sum of squares) and nothing traps,
# which lets GCC vectorise it. Values are IEEE-identical; only errno and exception flags could differ. One file
# only: the same flags on renderer.cpp slow its depth path by 2 %.
set_source_files_properties(headlight.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno;-fno-trapping-math>")
