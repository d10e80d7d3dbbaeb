# src/gen: `gen-houses` datasets (bytes depend on the seed only) and the episode rules, checked on the files.
bn_add_test(gen_tests SOURCES house_dataset_test.cpp LIBS batchnav_gen)

# gen-episodes, eval and scene-info on small buildings written the way users export them (tests/common/
# building_scenes.h) and on habitat-sim's test scenes, library calls and the command line.
bn_add_test(scene_episodes_tests SOURCES scene_episodes_test.cpp scene_cli_test.cpp real_scenes_test.cpp
  LIBS batchnav_gen batchnav_eval)
if(TARGET batchnav)
  add_dependencies(scene_episodes_tests batchnav)
  target_compile_definitions(scene_episodes_tests PRIVATE BN_BATCHNAV_EXE="$<TARGET_FILE:batchnav>")
endif()
