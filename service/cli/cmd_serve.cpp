// `annulus serve`: the gRPC advisory service (docs/interfaces.md). SIGTERM / SIGINT drain in-flight
// calls and exit 0.
#ifdef ANNULUS_HAVE_SERVER
#include <signal.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "annulus/core/error.hpp"
#include "cli/command.hpp"
#include "server/server.hpp"

namespace annulus::cli {
namespace {

const char* authSummary(server::AuthMode mode) {
  switch (mode) {
    case server::AuthMode::None:
      return "no call needs a token (--auth none)";
    case server::AuthMode::Mutating:
      return "mutating calls need the token";
    case server::AuthMode::All:
      return "every call needs the token (--auth all)";
  }
  return "";
}

int run(const Args& args) {
  server::ServerConfig config;
  if (auto path = args.value("config")) config = server::loadServerConfig(*path);
  if (auto v = args.value("model")) config.modelPath = *v;
  if (auto v = args.value("listen")) config.listenAddress = *v;
  if (auto v = args.value("metrics")) config.metricsAddress = *v;
  if (auto v = args.value("data-dir")) config.dataDir = *v;
  if (auto v = args.value("tls-cert")) config.tlsCertPath = *v;
  if (auto v = args.value("tls-key")) config.tlsKeyPath = *v;
  if (args.has("no-metrics")) config.metricsAddress.clear();
  if (auto v = args.value("models-dir")) config.modelsDir = *v;
  if (auto v = args.value("auth")) {
    const auto mode = server::authModeFromString(*v);
    if (!mode) throw InputError("--auth", "'" + *v + "' is not one of none | mutating | all");
    config.auth = *mode;
  }
  if (auto v = args.value("token-file")) {
    // The same reading as the config file's token_file: first line, CR LF stripped.
    config.bearerToken = server::readTokenFile(*v, "--token-file");
  } else if (const char* env = std::getenv("ANNULUS_TOKEN"); env != nullptr && *env != '\0') {
    config.bearerToken = env;
  }

  // Block the stop signals before any server thread starts, so that only sigwait sees them.
  sigset_t stopSignals;
  sigemptyset(&stopSignals);
  sigaddset(&stopSignals, SIGTERM);
  sigaddset(&stopSignals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stopSignals, nullptr);

  server::Server srv(config);
  const auto model = srv.models().current();
  std::cerr << "annulus serve: gRPC on " << config.listenAddress << " (port " << srv.grpcPort()
            << (config.tlsCertPath.empty() ? ", plaintext" : ", TLS")
            << "), metrics and dashboard on "
            << (config.metricsAddress.empty()
                    ? std::string("(off)")
                    : "http://127.0.0.1:" + std::to_string(srv.metricsPort()) + "/")
            << "; model "
            << (model ? model->info.name + " " + model->info.version
                      : std::string("none (NOT_SERVING)"))
            << "; " << authSummary(config.auth) << std::endl;
  if (!srv.tokenFile().empty())
    std::cerr << "annulus serve: the token is in " << srv.tokenFile()
              << (srv.tokenCreated() ? " (created now, mode 0600)" : "")
              << "; `annulus client --data-dir " << config.dataDir << "` sends it" << std::endl;
  std::cerr << "annulus serve: ReloadModel reads regular files under " << srv.modelsDir()
            << std::endl;
  if (auto readyFile = args.value("ready-file")) {
    // Written once both ports listen: scripts and tests wait for it instead of sleeping.
    std::ofstream(*readyFile) << nlohmann::json{{"grpc_port", srv.grpcPort()},
                                                {"metrics_port", srv.metricsPort()},
                                                {"pid", static_cast<int>(getpid())}}
                                     .dump()
                              << "\n";
  }
  int sig = 0;
  sigwait(&stopSignals, &sig);
  std::cerr << "annulus serve: signal " << sig << ", draining" << std::endl;
  // Unary calls get 3 s to finish; streams, watches and waiting reloads end at once, so the
  // process is gone within 5 s of the signal.
  srv.shutdown(std::chrono::seconds(3));
  std::cerr << "annulus serve: stopped" << std::endl;
  return kExitOk;
}

const Registrar reg{Command{
    "serve",
    "annulus serve [--config FILE] [--model MODEL.json] [--listen ADDR] [--metrics ADDR] "
    "[--data-dir DIR] [--token-file FILE] [--auth none|mutating|all] [--models-dir DIR] "
    "[--tls-cert PEM --tls-key PEM] [--no-metrics] [--ready-file FILE]",
    "the gRPC advisory service; defaults 127.0.0.1:50051, metrics and dashboard 127.0.0.1:9464, "
    "data ./var. Mutating calls need a bearer token (--auth mutating, the default; --auth all: "
    "every call; --auth none: no call): ANNULUS_TOKEN, --token-file, or else DATA_DIR/token, "
    "created with a random token on first start. ReloadModel reads only regular files under "
    "--models-dir (default: the start-up model's directory, or DATA_DIR/models)",
    {"config", "model", "listen", "metrics", "data-dir", "token-file", "tls-cert", "tls-key",
     "ready-file", "auth", "models-dir"},
    {"no-metrics"},
    run}};

}  // namespace
}  // namespace annulus::cli
#endif
