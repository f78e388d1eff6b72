# The settings of the downstream example's task (test/downstream: double_integrator) for
# library_task.test: its library, by file name (found on LD_LIBRARY_PATH, which the devel space's
# setup sets: the unit tests build it into devel/lib), small networks and a short warm-up.
task: double_integrator
task_library: libe2dc_test_downstream_tasks.so
hidden: 16
embed_dim: 8
batch_size: 16
num_quantiles: 8
summary_quantiles: 8
target_quantiles: 4
target_actions: 4
ucb_candidates: 4
ucb_lambda: 1
warmup_steps: 200
threads: 1
