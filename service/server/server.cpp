#include "server/server.hpp"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "annulus/core/error.hpp"
#include "server/advisory_service.hpp"
#include "server/client_limits.hpp"
#include "server/http_server.hpp"
#include "server/interceptors.hpp"
#include "server/metrics.hpp"
#include "server/recomputation_service.hpp"
#include "server/reload_worker.hpp"
#include "server/wits0_adapter.hpp"

namespace annulus::server {
namespace {

std::string readFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(what, "cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The keys of access and limits (auth, models_dir, max_model_bytes, max_*): true when `key` is
// one of them, with the value stored in `c` or a problem recorded.
bool readAccessKey(const std::string& key, const YAML::Node& value, ServerConfig& c,
                   ProblemList& problems) {
  if (key == "auth" || key == "models_dir") {
    std::string text;
    try {
      text = value.as<std::string>();
    } catch (const YAML::Exception&) {
      problems.add(key, "must be a string");
      return true;
    }
    if (key == "models_dir")
      c.modelsDir = text;
    else if (const auto m = authModeFromString(text))
      c.auth = *m;
    else
      problems.add(key, "'" + text + "' is not one of none | mutating | all");
    return true;
  }
  if (key != "max_model_bytes" && key != "max_streams_per_client" &&
      key != "max_watches_per_client" && key != "max_watches")
    return false;
  try {
    const long long v = value.as<long long>();
    const long long hi = key == "max_model_bytes" ? (1ll << 30) : 100000;
    if (v < 1 || v > hi) {
      problems.add(key,
                   "value " + std::to_string(v) + " must be in [1, " + std::to_string(hi) + "]");
    } else if (key == "max_model_bytes") {
      c.maxModelBytes = static_cast<std::size_t>(v);
    } else {
      int& out = key == "max_streams_per_client"   ? c.maxStreamsPerClient
                 : key == "max_watches_per_client" ? c.maxWatchesPerClient
                                                   : c.maxWatches;
      out = static_cast<int>(v);
    }
  } catch (const YAML::Exception&) {
    problems.add(key, "must be an integer");
  }
  return true;
}

void readString(const std::string& key, const YAML::Node& value, std::string& out,
                ProblemList& problems) {
  try {
    out = value.as<std::string>();
  } catch (const YAML::Exception&) {
    problems.add(key, "must be a string");
  }
}

// The plain string settings: the field `key` names, or null.
std::string* stringSetting(const std::string& key, ServerConfig& c) {
  static const std::map<std::string, std::string ServerConfig::*> top = {
      {"listen", &ServerConfig::listenAddress}, {"metrics", &ServerConfig::metricsAddress},
      {"model", &ServerConfig::modelPath},      {"data_dir", &ServerConfig::dataDir},
      {"tls_cert", &ServerConfig::tlsCertPath}, {"tls_key", &ServerConfig::tlsKeyPath},
      {"well", &ServerConfig::wellPath}};
  static const std::map<std::string, std::string jobs::SlurmConfig::*> slurm = {
      {"slurm_shared_dir", &jobs::SlurmConfig::sharedDir},
      {"slurm_partition", &jobs::SlurmConfig::partition},
      {"slurm_conf", &jobs::SlurmConfig::slurmConf},
      {"slurm_time_limit", &jobs::SlurmConfig::timeLimit},
      {"slurm_annulus_binary", &jobs::SlurmConfig::annulusBinary}};
  if (const auto it = top.find(key); it != top.end()) return &(c.*(it->second));
  if (const auto it = slurm.find(key); it != slurm.end()) return &(c.slurm.*(it->second));
  return nullptr;
}

// The integer settings of the recomputation queue and Slurm: the field `key` names and its range.
struct IntSetting {
  int* field = nullptr;
  long long lo = 0, hi = 0;
};

IntSetting intSetting(const std::string& key, ServerConfig& c) {
  if (key == "recomputation_threads") return {&c.recomputationThreads, 0, 1024};
  if (key == "recomputation_niceness") return {&c.recomputationNiceness, 0, 19};
  if (key == "recomputation_workers") return {&c.recomputationWorkers, 1, 64};
  if (key == "recomputation_queue_capacity") return {&c.recomputationQueueCapacity, 1, 10000};
  if (key == "slurm_max_tasks") return {&c.slurm.maxTasks, 1, 4096};
  if (key == "slurm_cpus_per_task") return {&c.slurm.cpusPerTask, 1, 64};
  return {};
}

void readInt(const std::string& key, const YAML::Node& value, const IntSetting& s,
             ProblemList& problems) {
  try {
    const long long v = value.as<long long>();
    if (v < s.lo || v > s.hi)
      problems.add(key, "value " + std::to_string(v) + " must be in [" + std::to_string(s.lo) +
                            ", " + std::to_string(s.hi) + "]");
    else
      *s.field = static_cast<int>(v);
  } catch (const YAML::Exception&) {
    problems.add(key, "must be an integer");
  }
}

// The settings that are neither plain strings nor plain integers: true when `key` is one of them.
bool readSpecialKey(const std::string& key, const YAML::Node& value, ServerConfig& c,
                    ProblemList& problems) {
  if (key == "token_file") {
    std::string tokenFile;
    readString(key, value, tokenFile, problems);
    if (!tokenFile.empty()) {
      try {
        c.bearerToken = readTokenFile(tokenFile, key);
      } catch (const InputError& e) {
        problems.add(key, e.problems().front().message);
      }
    }
  } else if (key == "max_message_bytes") {
    try {
      const long long v = value.as<long long>();
      if (v < 1024 || v > (64ll << 20))
        problems.add(key, "must be in [1024, 67108864] bytes");
      else
        c.maxMessageBytes = static_cast<int>(v);
    } catch (const YAML::Exception&) {
      problems.add(key, "must be an integer number of bytes");
    }
  } else if (key == "recomputation_checkpoint_wall_s") {
    try {
      const double v = value.as<double>();
      if (!(v >= 0.001 && v <= 1e6))
        problems.add(key, "value " + std::to_string(v) + " must be in [0.001, 1e6] s");
      else
        c.recomputationCheckpointWall_s = v;
    } catch (const YAML::Exception&) {
      problems.add(key, "must be a number of seconds");
    }
  } else if (key == "recomputation_executor") {
    readString(key, value, c.recomputationExecutor, problems);
    if (c.recomputationExecutor != "local" && c.recomputationExecutor != "slurm")
      problems.add(key, "'" + c.recomputationExecutor + "' is not one of local | slurm");
  } else if (key == "slurm_poll_interval_s") {
    try {
      c.slurm.pollInterval_s = value.as<double>();
    } catch (const YAML::Exception&) {
      problems.add(key, "must be a number of seconds");
    }
  } else if (key == "wits0") {
    c.wits0 = parseWits0Config(value, problems);
  } else {
    return false;
  }
  return true;
}

}  // namespace

ServerConfig loadServerConfig(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InputError(path, std::string("not a readable YAML file: ") + e.what());
  }
  ServerConfig c;
  ProblemList problems;
  if (!root.IsMap()) throw InputError(path, "must be a mapping of server settings");
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (std::string* field = stringSetting(key, c))
      readString(key, kv.second, *field, problems);
    else if (const IntSetting s = intSetting(key, c); s.field)
      readInt(key, kv.second, s, problems);
    else if (!readAccessKey(key, kv.second, c, problems) &&
             !readSpecialKey(key, kv.second, c, problems))
      problems.add(key,
                   "unknown key; known: listen, metrics, model, data_dir, well, token_file, auth, "
                   "models_dir, max_model_bytes, max_streams_per_client, "
                   "max_watches_per_client, max_watches, "
                   "tls_cert, tls_key, max_message_bytes, recomputation_workers, "
                   "recomputation_queue_capacity, recomputation_threads, recomputation_niceness, "
                   "recomputation_checkpoint_wall_s, recomputation_executor, slurm_shared_dir, "
                   "slurm_partition, slurm_conf, slurm_time_limit, slurm_annulus_binary, "
                   "slurm_cpus_per_task, slurm_max_tasks, slurm_poll_interval_s, wits0");
  }
  problems.throwIfAny();
  return c;
}

Server::Server(ServerConfig config) : config_(std::move(config)) {
  if (config_.tlsCertPath.empty() != config_.tlsKeyPath.empty())
    throw InputError("tls", "give both a certificate and a key, or neither");
  quietProtobufParseErrors();
  // Secure by default: without a configured token, the data directory's (created on first start).
  if (config_.auth != AuthMode::None && config_.bearerToken.empty()) {
    config_.bearerToken = loadOrCreateToken(config_.dataDir, &tokenCreated_);
    tokenFile_ = tokenFilePath(config_.dataDir);
  }
  if (config_.auth == AuthMode::None) config_.bearerToken.clear();
  if (config_.modelsDir.empty())
    config_.modelsDir = !config_.modelPath.empty()
                            ? std::filesystem::absolute(config_.modelPath).parent_path().string()
                            : (std::filesystem::path(config_.dataDir) / "models").string();
  store_ = std::make_unique<ModelStore>();
  metrics_ = std::make_unique<Metrics>();
  limiter_ = std::make_unique<ClientLimiter>(ClientLimiter::Limits{
      config_.maxStreamsPerClient, config_.maxWatchesPerClient, config_.maxWatches});
  reloads_ = std::make_unique<ReloadWorker>();
  if (!config_.metricsAddress.empty())
    http_ =
        std::make_unique<MetricsHttpServer>(config_.metricsAddress, metrics_->registry(),
                                            config_.dashboardSamplePeriod_s, &metrics_->wellBoard);
  advisory_ =
      std::make_unique<AdvisoryServiceImpl>(*store_, *metrics_, config_, *limiter_, *reloads_);
  recomputation_ =
      std::make_unique<RecomputationServiceImpl>(config_, *store_, *metrics_, *limiter_);
  if (http_) http_->setRecomputationSource([this] { return recomputation_->dashboardJson(); });

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  std::shared_ptr<grpc::ServerCredentials> creds;
  if (!config_.tlsCertPath.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back(
        {readFile(config_.tlsKeyPath, "tls_key"), readFile(config_.tlsCertPath, "tls_cert")});
    creds = grpc::SslServerCredentials(ssl);
  } else {
    creds = grpc::InsecureServerCredentials();
  }
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config_.listenAddress, creds, &grpcPort_);
  builder.RegisterService(advisory_.get());
  builder.RegisterService(recomputation_.get());
  builder.SetMaxReceiveMessageSize(config_.maxMessageBytes);
  builder.SetMaxSendMessageSize(config_.maxMessageBytes);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<CallGuardFactory>(*metrics_, *limiter_));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  server_ = builder.BuildAndStart();
  if (!server_ || grpcPort_ == 0)
    throw std::runtime_error("cannot listen for gRPC on " + config_.listenAddress);

  store_->setServingListener([this](bool serving) { setServing(serving); });
  std::string modelPath = config_.modelPath;
  const std::filesystem::path remembered = std::filesystem::path(config_.dataDir) / "active-model";
  if (modelPath.empty() && !config_.dataDir.empty() && std::filesystem::exists(remembered)) {
    std::ifstream(remembered) >> modelPath;
  }
  if (modelPath.empty()) {
    setServing(false);
  } else {
    try {
      advisory_->activate(modelPath);
    } catch (...) {
      shutdown(std::chrono::milliseconds(0));
      throw;
    }
  }
  if (config_.wits0.enabled) {
    try {
      wits0_ = std::make_unique<Wits0Adapter>(config_.wits0, *store_, *metrics_, advisory_->well());
    } catch (...) {
      shutdown(std::chrono::milliseconds(0));
      throw;
    }
  }
}

Server::~Server() { shutdown(std::chrono::milliseconds(0)); }

int Server::metricsPort() const { return http_ ? http_->port() : 0; }

void Server::setServing(bool serving) {
  // NOT_SERVING while no model is loaded and during the instant of a reload swap.
  const bool on = serving && store_->current() != nullptr;
  grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService();
  if (health == nullptr) return;
  health->SetServingStatus(on);
  health->SetServingStatus("annulus.v1.AdvisoryService", on);
}

void Server::shutdown(std::chrono::milliseconds drain) {
  // Waiting reloads are answered UNAVAILABLE; one being read finishes (its size is capped).
  if (reloads_) reloads_->shutdown();
  // Watches end with UNAVAILABLE; running recomputations stop here and stay RUNNING in the store:
  // the next start re-queues them.
  if (recomputation_) recomputation_->shutdown();
  if (shutDown_) return;
  shutDown_ = true;
  wits0_.reset();  // stops the EDR link before the model and metrics go
  if (server_) {
    // Health first, so load balancers stop sending; then let the unary calls in flight finish (up
    // to `drain`) before gRPC stops the server and cancels the streams. gRPC's own
    // Shutdown(deadline) also waits on its internal callback bookkeeping, which would hold every
    // drain for the whole deadline.
    if (auto* health = server_->GetHealthCheckService()) health->Shutdown();
    const auto until = std::chrono::steady_clock::now() + drain;
    while (metrics_->inFlight() > 0 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    server_->Shutdown(std::chrono::system_clock::now() +
                      std::chrono::milliseconds(drain.count() > 0 ? 100 : 0));
    server_->Wait();
  }
  http_.reset();
}

}  // namespace annulus::server
