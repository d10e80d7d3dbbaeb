# --save-vis: drawing on hand-made maps (vis_draw_test) and end to end through RunEvaluation (vis_eval_test).
bn_add_test(vis_tests SOURCES vis_draw_test.cpp vis_eval_test.cpp LIBS batchnav_eval batchnav_gen batchnav_sim ${OpenCV_LIBS})
target_include_directories(vis_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(vis_tests batchnav)
target_compile_definitions(vis_tests PRIVATE BN_BATCHNAV_BIN="$<TARGET_FILE:batchnav>")
