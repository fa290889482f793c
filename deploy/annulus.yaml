# Example `annulus serve --config deploy/annulus.yaml`. Flags override these keys.
listen: 127.0.0.1:50051          # gRPC (AdvisoryService, grpc.health.v1, reflection)
metrics: 127.0.0.1:9464          # Prometheus /metrics and the dashboard at /
data_dir: ./var                  # remembers the active model across restarts
# model: models/annulus-model.json
# token_file: /etc/annulus/token  # bearer token for ReloadModel and recomputation calls
# tls_cert: /etc/annulus/server.crt
# tls_key: /etc/annulus/server.key
max_message_bytes: 1048576
