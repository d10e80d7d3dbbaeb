# Sharding and merging (eval --shard I/N, batchnav merge): the partition, the merge checks, the determinism of
# sharded runs against one unsharded run, and `slurm eval` against a real one-node SLURM cluster.
bn_add_test(shard_tests SOURCES shard_partition_test.cpp merge_test.cpp shard_eval_test.cpp LIBS batchnav_eval)
add_dependencies(shard_tests batchnav)
target_compile_definitions(shard_tests PRIVATE BN_BATCHNAV_BIN="$<TARGET_FILE:batchnav>")
