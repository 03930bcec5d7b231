# The SLURM job scripts (tools/slurm) on a private one-node cluster: label "cluster", which the
# README's test command leaves out (-LE cluster) and .ci/run runs last, after
# .ci/install-cluster. About a minute; the daemons it starts are stopped by pid whatever happens.
add_test(NAME slurm_array_merge_and_requeue
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster.sh $<TARGET_FILE:wabench>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/slurm_cluster)
set_tests_properties(slurm_array_merge_and_requeue
                     PROPERTIES LABELS cluster RUN_SERIAL TRUE TIMEOUT 900)
