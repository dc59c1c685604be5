# A real Slurm round trip of `sca sweep --slurm` (tests/slurm/run_slurm_test.sh):
# starts munged, slurmctld and slurmd (scripts/slurm/cluster.sh), submits a
# sharded study, compares its study.csv with the same study run locally, then
# cancels an array task midway and checks that the table names the missing run
# and that a resubmission runs only that run. Needs root and slurm-wlm + munge
# (scripts/install-deps.sh); fails with the daemons' logs when they cannot start.
add_test(NAME cli.sweep_slurm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_slurm_test.sh $<TARGET_FILE:sca> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.sweep_slurm PROPERTIES TIMEOUT 400)
