#pragma once
// The annulus gRPC server: AdvisoryService, grpc.health.v1 and server reflection on one port,
// Prometheus metrics and the dashboard on another. A thin adapter over annulus::Advisor.
#include <chrono>
#include <memory>
#include <string>

#include "jobs/slurm.hpp"
#include "server/model_store.hpp"

namespace grpc {
class Server;
}

namespace annulus::server {

class Metrics;
class MetricsHttpServer;
class AdvisoryServiceImpl;
class RecomputationServiceImpl;

struct ServerConfig {
  std::string listenAddress = "127.0.0.1:50051";  // host:port; port 0 picks a free one
  std::string metricsAddress = "127.0.0.1:9464";  // host:port; empty = no metrics port
  std::string modelPath;                          // empty: dataDir/active-model, if any
  std::string dataDir = "./var";                  // remembers the active model across restarts
  std::string bearerToken;                        // empty: mutating calls are open
  std::string tlsCertPath;                        // PEM; with tlsKeyPath enables TLS
  std::string tlsKeyPath;
  int maxMessageBytes = 1 << 20;                  // per message, both directions
  double dashboardSamplePeriod_s = 1.0;
  int recomputationWorkers = 1;                   // full runs at a time
  // The study's field strategies; the default is used when it exists (run from the repo root).
  std::string rulesPath = "models/advisory/field-strategies.yaml";
  int recomputationQueueCapacity = 16;            // queued runs; more -> RESOURCE_EXHAUSTED
  int recomputationThreads = 0;                   // solver threads per run; 0 = all cores but one
  int recomputationNiceness = 10;                 // nice of the recomputation threads (0..19)
  // Local recomputations checkpoint every this many seconds of wall time into
  // DATA/recomputations/ID/checkpoint/ and resume from there after a restart (docs/checkpoints.md).
  double recomputationCheckpointWall_s = 60.0;
  std::string recomputationExecutor = "local";    // local | slurm (sbatch of `annulus simulate`)
  jobs::SlurmConfig slurm;                        // with executor slurm; sharedDir empty: dataDir/slurm
};

// Reads the config file (YAML, keys as in deploy/annulus.yaml); unknown keys are an InputError.
ServerConfig loadServerConfig(const std::string& path);

class Server {
 public:
  // Binds both ports and starts serving; loads the model when one is configured. Throws
  // InputError for a bad model or config, std::runtime_error when a port cannot be bound.
  explicit Server(ServerConfig config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int grpcPort() const { return grpcPort_; }
  int metricsPort() const;  // 0 when metrics are off
  std::string grpcTarget() const { return "127.0.0.1:" + std::to_string(grpcPort_); }
  ModelStore& models() { return *store_; }
  Metrics& metrics() { return *metrics_; }

  // Stops accepting calls, lets in-flight ones finish for up to `drain`, then cancels the rest.
  void shutdown(std::chrono::milliseconds drain = std::chrono::seconds(5));

 private:
  void setServing(bool serving);

  ServerConfig config_;
  std::unique_ptr<ModelStore> store_;
  std::unique_ptr<Metrics> metrics_;
  std::unique_ptr<MetricsHttpServer> http_;
  std::unique_ptr<AdvisoryServiceImpl> advisory_;
  std::unique_ptr<RecomputationServiceImpl> recomputation_;
  std::unique_ptr<grpc::Server> server_;
  int grpcPort_ = 0;
  bool shutDown_ = false;
};

}  // namespace annulus::server
