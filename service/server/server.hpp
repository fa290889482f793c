#pragma once
// The annulus gRPC server: AdvisoryService, grpc.health.v1 and server reflection on one port,
// Prometheus metrics and the dashboard on another. A thin adapter over annulus::Advisor.
#include <chrono>
#include <memory>
#include <string>

#include "jobs/slurm.hpp"
#include "server/auth.hpp"
#include "server/model_store.hpp"
#include "server/wits0_config.hpp"

namespace grpc {
class Server;
}

namespace annulus::server {

class Metrics;
class MetricsHttpServer;
class AdvisoryServiceImpl;
class RecomputationServiceImpl;
class ReloadWorker;
class ClientLimiter;
class Wits0Adapter;

struct ServerConfig {
  std::string listenAddress = "127.0.0.1:50051";  // host:port; port 0 picks a free one
  std::string metricsAddress = "127.0.0.1:9464";  // host:port; empty = no metrics port
  std::string modelPath;                          // empty: dataDir/active-model, if any
  std::string dataDir = "./var";                  // remembers the active model across restarts
  // Empty with auth != none: read from dataDir/token, or created there (mode 0600) on first start.
  std::string bearerToken;
  AuthMode auth = AuthMode::Mutating;  // none | mutating | all (see server/auth.hpp)
  // ReloadModel reads only regular files under this directory, of at most maxModelBytes.
  // Empty: the directory of the start-up model, or dataDir/models without one.
  std::string modelsDir;
  std::size_t maxModelBytes = 16u << 20;
  int maxStreamsPerClient = 8;   // concurrent StreamAdvisories per client address
  int maxWatchesPerClient = 16;  // concurrent WatchRecomputation per client
  int maxWatches = 256;          // concurrent WatchRecomputation in all
  std::string tlsCertPath;       // PEM; with tlsKeyPath enables TLS
  std::string tlsKeyPath;
  int maxMessageBytes = 1 << 20;  // per message, both directions
  double dashboardSamplePeriod_s = 1.0;
  int recomputationWorkers = 1;  // full runs at a time
  // The study's field strategies; the default is used when it exists (run from the repo root).
  std::string rulesPath = "models/advisory/field-strategies.yaml";
  int recomputationQueueCapacity = 16;  // queued runs; more -> RESOURCE_EXHAUSTED
  int recomputationThreads = 0;         // solver threads per run; 0 = all cores but one
  int recomputationNiceness = 10;       // nice of the recomputation threads (0..19)
  // Local recomputations checkpoint every this many seconds of wall time into
  // DATA/recomputations/ID/checkpoint/ and resume from there after a restart (docs/checkpoints.md).
  double recomputationCheckpointWall_s = 60.0;
  std::string recomputationExecutor = "local";  // local | slurm (sbatch of `annulus simulate`)
  jobs::SlurmConfig slurm;  // with executor slurm; sharedDir empty: dataDir/slurm
  Wits0Config wits0;        // off unless the config file has `wits0:`
  // The well file (docs/torque-drag.md) every telemetry stream without its own
  // StreamConfig.well_yaml, and EstimateFriction, use; empty: none (config key `well:`).
  std::string wellPath;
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
  // The token the calls need (empty with auth none) and the file it came from, if any.
  const std::string& token() const { return config_.bearerToken; }
  const std::string& tokenFile() const { return tokenFile_; }
  bool tokenCreated() const { return tokenCreated_; }
  const std::string& modelsDir() const { return config_.modelsDir; }
  int metricsPort() const;  // 0 when metrics are off
  std::string grpcTarget() const { return "127.0.0.1:" + std::to_string(grpcPort_); }
  ModelStore& models() { return *store_; }
  Metrics& metrics() { return *metrics_; }
  Wits0Adapter* wits0() { return wits0_.get(); }  // null unless configured

  // Stops accepting calls, lets in-flight ones finish for up to `drain`, then cancels the rest.
  void shutdown(std::chrono::milliseconds drain = std::chrono::seconds(5));

 private:
  void setServing(bool serving);

  ServerConfig config_;
  std::unique_ptr<ModelStore> store_;
  std::unique_ptr<Metrics> metrics_;
  std::unique_ptr<ClientLimiter> limiter_;
  std::unique_ptr<ReloadWorker> reloads_;
  std::unique_ptr<MetricsHttpServer> http_;
  std::unique_ptr<AdvisoryServiceImpl> advisory_;
  std::unique_ptr<RecomputationServiceImpl> recomputation_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<Wits0Adapter> wits0_;  // the rig EDR link, when configured
  int grpcPort_ = 0;
  bool shutDown_ = false;
  std::string tokenFile_;
  bool tokenCreated_ = false;
};

}  // namespace annulus::server
