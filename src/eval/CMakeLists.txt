# The evaluator: configs -> datasets -> batches -> result files. Every .cpp here belongs to batchnav_eval.
# It sits above every other module, so it links each one that exists (they are added before it).
file(GLOB eval_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(eval_deps batchnav_core batchnav_data)
foreach(module kernels perception scene render nav llm sim)
  if(TARGET batchnav_${module})
    list(APPEND eval_deps batchnav_${module})
  endif()
endforeach()
bn_add_library(batchnav_eval
  SOURCES ${eval_sources}
  PUBLIC_LIBS ${eval_deps}
  PRIVATE_LIBS yaml-cpp nlohmann_json::nlohmann_json ${OpenCV_LIBS})
# episode_vis_draw.cpp draws the --save-vis PNGs with OpenCV (imgproc + imgcodecs).
target_include_directories(batchnav_eval PRIVATE ${OpenCV_INCLUDE_DIRS})
