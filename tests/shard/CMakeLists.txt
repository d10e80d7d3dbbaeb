# Sharding and merging (eval --shard I/N, batchnav merge): the partition, the merge checks, the determinism of
# sharded runs against one unsharded run, and `slurm eval` against a real one-node SLURM cluster.
bn_add_test(shard_tests SOURCES shard_partition_test.cpp merge_test.cpp shard_eval_test.cpp slurm_plan_test.cpp LIBS batchnav_eval batchnav_gen)
add_dependencies(shard_tests batchnav)
target_compile_definitions(shard_tests PRIVATE BN_BATCHNAV_BIN="$<TARGET_FILE:batchnav>")
# The real-SLURM test (a private one-node cluster; needs root, munge and slurm-wlm): it fails, with the daemons'
# logs, when the cluster cannot start, and is skipped only when those packages are not installed.
add_test(NAME slurm_eval_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_eval_test.sh $<TARGET_FILE:batchnav> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/test_tmp/slurm)
set_tests_properties(slurm_eval_test PROPERTIES TIMEOUT 300 LABELS slurm SKIP_RETURN_CODE 77)
