bn_add_test(render_tests SOURCES renderer_test.cpp camera_test.cpp test_scenes_test.cpp LIBS batchnav_render)
