#include "server/server.hpp"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "annulus/core/error.hpp"
#include "server/advisory_service.hpp"
#include "server/http_server.hpp"
#include "server/recomputation_service.hpp"
#include "server/metrics.hpp"

namespace annulus::server {
namespace {

std::string readFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(what, "cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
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
  auto str = [&](const std::string& key, std::string& out) {
    try {
      out = root[key].as<std::string>();
    } catch (const YAML::Exception&) {
      problems.add(key, "must be a string");
    }
  };
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key == "listen") str(key, c.listenAddress);
    else if (key == "metrics") str(key, c.metricsAddress);
    else if (key == "model") str(key, c.modelPath);
    else if (key == "data_dir") str(key, c.dataDir);
    else if (key == "tls_cert") str(key, c.tlsCertPath);
    else if (key == "tls_key") str(key, c.tlsKeyPath);
    else if (key == "token_file") {
      std::string tokenFile;
      str(key, tokenFile);
      if (!tokenFile.empty()) {
        std::string t = readFile(tokenFile, key);
        while (!t.empty() && (t.back() == '\n' || t.back() == '\r' || t.back() == ' ')) t.pop_back();
        if (t.empty()) problems.add(key, "'" + tokenFile + "' is empty");
        c.bearerToken = t;
      }
    } else if (key == "max_message_bytes") {
      try {
        const long long v = kv.second.as<long long>();
        if (v < 1024 || v > (64ll << 20)) problems.add(key, "must be in [1024, 67108864] bytes");
        else c.maxMessageBytes = static_cast<int>(v);
      } catch (const YAML::Exception&) {
        problems.add(key, "must be an integer number of bytes");
      }
    } else if (key == "recomputation_checkpoint_wall_s") {
      try {
        const double v = kv.second.as<double>();
        if (!(v >= 0.001 && v <= 1e6)) problems.add(key, "value " + std::to_string(v) + " must be in [0.001, 1e6] s");
        else c.recomputationCheckpointWall_s = v;
      } catch (const YAML::Exception&) {
        problems.add(key, "must be a number of seconds");
      }
    } else if (key == "recomputation_threads" || key == "recomputation_niceness") {
      try {
        const long long v = kv.second.as<long long>();
        const long long hi = key == "recomputation_niceness" ? 19 : 1024;
        if (v < 0 || v > hi) problems.add(key, "value " + std::to_string(v) + " must be in [0, " + std::to_string(hi) + "]");
        else if (key == "recomputation_threads") c.recomputationThreads = static_cast<int>(v);
        else c.recomputationNiceness = static_cast<int>(v);
      } catch (const YAML::Exception&) {
        problems.add(key, "must be an integer");
      }
    } else if (key == "recomputation_workers" || key == "recomputation_queue_capacity" ||
               key == "slurm_cpus_per_task") {
      try {
        const long long v = kv.second.as<long long>();
        const long long hi = key == "recomputation_queue_capacity" ? 10000 : 64;
        if (v < 1 || v > hi) problems.add(key, "value " + std::to_string(v) + " must be in [1, " + std::to_string(hi) + "]");
        else if (key == "recomputation_workers") c.recomputationWorkers = static_cast<int>(v);
        else if (key == "recomputation_queue_capacity") c.recomputationQueueCapacity = static_cast<int>(v);
        else c.slurm.cpusPerTask = static_cast<int>(v);
      } catch (const YAML::Exception&) {
        problems.add(key, "must be an integer");
      }
    } else if (key == "recomputation_executor") {
      str(key, c.recomputationExecutor);
      if (c.recomputationExecutor != "local" && c.recomputationExecutor != "slurm")
        problems.add(key, "'" + c.recomputationExecutor + "' is not one of local | slurm");
    } else if (key == "slurm_shared_dir") str(key, c.slurm.sharedDir);
    else if (key == "slurm_partition") str(key, c.slurm.partition);
    else if (key == "slurm_conf") str(key, c.slurm.slurmConf);
    else if (key == "slurm_time_limit") str(key, c.slurm.timeLimit);
    else if (key == "slurm_annulus_binary") str(key, c.slurm.annulusBinary);
    else if (key == "slurm_poll_interval_s") {
      try {
        c.slurm.pollInterval_s = kv.second.as<double>();
      } catch (const YAML::Exception&) {
        problems.add(key, "must be a number of seconds");
      }
    } else {
      problems.add(key, "unknown key; known: listen, metrics, model, data_dir, token_file, "
                        "tls_cert, tls_key, max_message_bytes, recomputation_workers, "
                        "recomputation_queue_capacity, recomputation_threads, recomputation_niceness, "
                        "recomputation_executor, slurm_shared_dir, "
                        "slurm_partition, slurm_conf, slurm_time_limit, slurm_annulus_binary, "
                        "slurm_cpus_per_task, slurm_poll_interval_s");
    }
  }
  problems.throwIfAny();
  return c;
}

Server::Server(ServerConfig config) : config_(std::move(config)) {
  if (config_.tlsCertPath.empty() != config_.tlsKeyPath.empty())
    throw InputError("tls", "give both a certificate and a key, or neither");
  store_ = std::make_unique<ModelStore>();
  metrics_ = std::make_unique<Metrics>();
  if (!config_.metricsAddress.empty())
    http_ = std::make_unique<MetricsHttpServer>(config_.metricsAddress, metrics_->registry(),
                                                config_.dashboardSamplePeriod_s);
  advisory_ = std::make_unique<AdvisoryServiceImpl>(*store_, *metrics_, config_);
  recomputation_ = std::make_unique<RecomputationServiceImpl>(config_, *store_, *metrics_);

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
  // Running recomputations stop here and stay RUNNING in the store: the next start re-queues them.
  if (recomputation_) recomputation_->shutdown();
  if (shutDown_) return;
  shutDown_ = true;
  if (server_) {
    // Health first, so load balancers stop sending; then let the calls in flight finish (up to
    // `drain`) before gRPC stops the server. gRPC's own Shutdown(deadline) also waits on its
    // internal callback bookkeeping, which would hold every drain for the whole deadline.
    if (auto* health = server_->GetHealthCheckService()) health->Shutdown();
    const auto until = std::chrono::steady_clock::now() + drain;
    while (metrics_->inFlight() > 0 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    server_->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(drain.count() > 0 ? 100 : 0));
    server_->Wait();
  }
  http_.reset();
}

}  // namespace annulus::server
