# Example `annulus serve --config deploy/annulus.yaml`. Flags override these keys.
listen: 127.0.0.1:50051          # gRPC (AdvisoryService, grpc.health.v1, reflection)
metrics: 127.0.0.1:9464          # Prometheus /metrics and the dashboard at /
data_dir: ./var                  # remembers the active model across restarts
# model: models/annulus-model.json
# well: models/wells/j-well.yaml   # the whole well: friction from TQA/HKLA against it for streams
#                                 # without their own StreamConfig.well_yaml, WITS0 and
#                                 # EstimateFriction (docs/torque-drag.md sec. 12)
# token_file: /etc/annulus/token  # bearer token; default data_dir/token, created on first start
# auth: mutating                  # none | mutating (ReloadModel, Submit/Cancel) | all (every call)
# models_dir: /srv/annulus/models # ReloadModel reads only regular files here (default: the
#                                 # start-up model's directory, or data_dir/models)
# max_model_bytes: 16777216
# max_streams_per_client: 8       # concurrent StreamAdvisories per client address
# max_watches_per_client: 16      # concurrent WatchRecomputation per client address
# max_watches: 256                # concurrent WatchRecomputation in all
# tls_cert: /etc/annulus/server.crt
# tls_key: /etc/annulus/server.key
max_message_bytes: 1048576
# recomputation_workers: 1          # full runs at a time
# recomputation_queue_capacity: 16  # queued runs; more -> RESOURCE_EXHAUSTED
# recomputation_threads: 0          # solver threads per run; 0 = all cores but one
# recomputation_niceness: 10        # recomputations yield the CPU to prediction traffic
# recomputation_checkpoint_wall_s: 60  # a checkpoint every 60 s of wall time; a restarted, killed
#                                      # or requeued job resumes from it (docs/checkpoints.md)
# recomputation_executor: local     # local | slurm: sbatch of `annulus simulate` per recomputation
# slurm_shared_dir: /shared/annulus # seen by the compute nodes (default data_dir/slurm)
# slurm_conf: /etc/slurm/slurm.conf # SLURM_CONF for sbatch/scontrol/scancel
# slurm_partition: compute
# slurm_time_limit: "02:00:00"
# slurm_annulus_binary: /opt/annulus/bin/annulus   # as the nodes see it (default: this binary)
# slurm_cpus_per_task: 2
# slurm_max_tasks: 1                # MPI tasks per two-way recomputation: one per fluid strip of the
#                                   # preset-applied scenario, at most this (sbatch --ntasks=K,
#                                   # srun --mpi=pmix annulus simulate); 1 = one process per job
# slurm_poll_interval_s: 1.0
# wits0:                            # the rig EDR's WITS Level 0 feed (docs/rig-data.md)
#   mode: client                    # client: connect to the EDR; listen: accept one EDR
#   address: 10.0.0.20:5000
#   map: default                    # record 01, or a YAML file {"0118": TQA, ...}
#   units: metric                   # metric | us
#   send_after_receive: false
#   advice: {record: 1, items: {"0141": predicted_torque, "0142": predicted_torque_sigma,
#            "0143": friction_estimate, "0144": resonance_risk_level, "0145": recommended_rpm}}
