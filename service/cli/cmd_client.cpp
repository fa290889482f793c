// `annulus client`: a small C++ client of the service (and its load generator).
#ifdef ANNULUS_HAVE_SERVER
#include <grpcpp/grpcpp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "annulus/v1/advisory.grpc.pb.h"
#include "annulus/v1/recomputation.grpc.pb.h"
#include "cli/command.hpp"
#include "google/protobuf/util/json_util.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "server/auth.hpp"
#include "server/loadgen.hpp"
#include "server/validation.hpp"

namespace annulus::cli {
namespace {

// --set KEY=VALUE over the OperatingPoint fields (proto names, SI units).
v1::OperatingPoint pointFromSets(const Args& args) {
  v1::OperatingPoint p;
  p.set_rotary_speed_rpm(600);
  const std::map<std::string, void (v1::OperatingPoint::*)(double)> setters = {
      {"rotary_speed_rpm", &v1::OperatingPoint::set_rotary_speed_rpm},
      {"feed_force_N", &v1::OperatingPoint::set_feed_force_n},
      {"flow_rate_L_min", &v1::OperatingPoint::set_flow_rate_l_min},
      {"kinematic_viscosity_m2_s", &v1::OperatingPoint::set_kinematic_viscosity_m2_s},
      {"density_kg_m3", &v1::OperatingPoint::set_density_kg_m3},
      {"friction_coefficient", &v1::OperatingPoint::set_friction_coefficient},
      {"formation_modulus_Pa", &v1::OperatingPoint::set_formation_modulus_pa},
      {"pump_pressure_Pa", &v1::OperatingPoint::set_pump_pressure_pa}};
  for (const std::string& kv : args.values("set")) {
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    const auto it = setters.find(key);
    if (eq == std::string::npos || it == setters.end()) {
      std::string known;
      for (const auto& [k, _] : setters) known += " " + k;
      throw InputError("--set " + key, "expected KEY=VALUE with KEY one of" + known);
    }
    (p.*(it->second))(parseNumber("--set " + key, kv.substr(eq + 1)));
  }
  return p;
}

std::string toJson(const google::protobuf::Message& m) {
  std::string out;
  google::protobuf::util::JsonPrintOptions o;
  o.add_whitespace = true;
  o.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(m, &out, o);
  return out;
}

int report(const grpc::Status& s) {
  if (s.ok()) return kExitOk;
  std::cerr << "annulus client: " << s.error_code() << " " << s.error_message() << "\n";
  return s.error_code() == grpc::StatusCode::INVALID_ARGUMENT ? kExitBadInput : kExitFailure;
}

// The bearer token: $ANNULUS_TOKEN, else --token-file, else the server's DATA_DIR/token
// (--data-dir, default ./var) when it exists; empty when none is found.
std::string clientToken(const Args& args) {
  if (const char* env = std::getenv("ANNULUS_TOKEN"); env != nullptr && *env != '\0') return env;
  if (auto f = args.value("token-file")) return server::readTokenFile(*f, "--token-file");
  const std::string path = server::tokenFilePath(args.value("data-dir").value_or("./var"));
  if (std::filesystem::exists(path)) return server::readTokenFile(path, "--data-dir");
  return {};
}

// One client invocation: its flags, the channel and the token every call carries.
struct Call {
  const Args& args;
  std::string target;
  std::shared_ptr<grpc::Channel> channel;
  std::string token;
  // Every call carries the token when there is one: a server with --auth all needs it for reads.
  void prepare(grpc::ClientContext& ctx) const {
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    if (!token.empty()) ctx.AddMetadata("authorization", "Bearer " + token);
  }
};

// A unary call whose response is printed as JSON: send(ctx, resp) makes the call.
template <class Response, class Send>
int printCall(const Call& c, Send&& send) {
  Response resp;
  grpc::ClientContext ctx;
  c.prepare(ctx);
  const grpc::Status s = send(ctx, resp);
  if (s.ok()) std::cout << toJson(resp) << "\n";
  return report(s);
}

std::string readText(const std::string& file, const std::string& what) {
  std::ifstream in(file);
  if (!in) throw InputError(what, "cannot read '" + file + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int predict(const Call& c) {
  auto stub = v1::AdvisoryService::NewStub(c.channel);
  v1::PredictRequest req;
  *req.mutable_point() = pointFromSets(c.args);
  req.set_strict_envelope(c.args.has("strict"));
  return printCall<v1::PredictResponse>(
      c, [&](auto& ctx, auto& resp) { return stub->Predict(&ctx, req, &resp); });
}

int health(const Call& c) {
  auto stub = grpc::health::v1::Health::NewStub(c.channel);
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(c.args.value("service").value_or(""));
  grpc::health::v1::HealthCheckResponse resp;
  grpc::ClientContext ctx;
  c.prepare(ctx);
  const grpc::Status s = stub->Check(&ctx, req, &resp);
  if (s.ok())
    std::cout << grpc::health::v1::HealthCheckResponse::ServingStatus_Name(resp.status()) << "\n";
  return report(s);
}

int models(const Call& c) {
  auto stub = v1::AdvisoryService::NewStub(c.channel);
  return printCall<v1::ListModelsResponse>(c, [&](auto& ctx, auto& resp) {
    return stub->ListModels(&ctx, v1::ListModelsRequest{}, &resp);
  });
}

int reload(const Call& c) {
  auto stub = v1::AdvisoryService::NewStub(c.channel);
  v1::ReloadModelRequest req;
  req.set_path(c.args.value("path").value_or(""));
  return printCall<v1::ReloadModelResponse>(
      c, [&](auto& ctx, auto& resp) { return stub->ReloadModel(&ctx, req, &resp); });
}

int torqueDrag(const Call& c) {
  auto stub = v1::AdvisoryService::NewStub(c.channel);
  v1::TorqueDragRequest req;
  req.set_well_yaml(readText(c.args.positional(1, "WELL.yaml"), "WELL.yaml"));
  req.set_operation(c.args.value("operation").value_or(""));
  if (auto v = c.args.value("bit-depth")) req.set_bit_depth_m(parseNumber("--bit-depth", *v));
  req.set_include_profiles(c.args.has("profiles"));
  return printCall<v1::TorqueDragResponse>(
      c, [&](auto& ctx, auto& resp) { return stub->TorqueDrag(&ctx, req, &resp); });
}

int loadgen(const Call& c) {
  server::LoadSpec spec;
  spec.target = c.target;
  spec.token = c.token;
  if (auto v = c.args.value("rate")) spec.rate_per_s = parseNumber("--rate", *v);
  if (auto v = c.args.value("duration")) spec.duration_s = parseNumber("--duration", *v);
  if (auto v = c.args.value("channels"))
    spec.channels = static_cast<int>(parseNumber("--channels", *v));
  ProblemList problems;
  problems.requireRange("--rate", spec.rate_per_s, 1.0, 1e6, "1/s");
  problems.requireRange("--duration", spec.duration_s, 0.1, 3600.0, "s");
  problems.requireRange("--channels", spec.channels, 1, 64, "");
  const v1::OperatingPoint p = pointFromSets(c.args);
  spec.point = server::toOperatingPoint(p, "--set ", problems);
  problems.throwIfAny();
  const server::LoadResult r = server::runPredictLoad(spec);
  std::cout << (c.args.has("json") ? r.json() : r.summary()) << "\n";
  if (!r.firstError.empty()) std::cerr << "first error: " << r.firstError << "\n";
  return r.failed == 0 ? kExitOk : kExitFailure;
}

// Submits a recomputation: --scenario FILE, or the operating point (--set) on the model's
// geometry.
int recompute(const Call& c) {
  auto stub = v1::RecomputationService::NewStub(c.channel);
  v1::SubmitRecomputationRequest req;
  v1::Recomputation* r = req.mutable_recomputation();
  if (auto f = c.args.value("scenario"))
    r->set_scenario_yaml(readText(*f, "--scenario"));
  else
    *r->mutable_point() = pointFromSets(c.args);
  r->set_fidelity(c.args.value("fidelity").value_or("calibration"));
  r->set_fluid_model(c.args.value("fluid-model").value_or("two-way"));
  req.set_request_id(c.args.value("request-id").value_or(""));
  return printCall<v1::Recomputation>(
      c, [&](auto& ctx, auto& resp) { return stub->SubmitRecomputation(&ctx, req, &resp); });
}

// One line a person reads: "recomputations/ID RUNNING 54.0 %, ETA 2 min 10 s (attempt 2, resumed
// at 52 %)". The ETA is the server's, from the run's measured rate.
std::string statusLine(const v1::Recomputation& r) {
  std::string state = v1::RecomputationState_Name(r.state());
  const std::string prefix = "RECOMPUTATION_STATE_";
  if (state.rfind(prefix, 0) == 0) state = state.substr(prefix.size());
  char pct[32];
  std::snprintf(pct, sizeof pct, "%.1f %%", 100.0 * r.progress());
  std::string line = r.name() + " " + state + " " + pct;
  if (r.state() == v1::RECOMPUTATION_STATE_RUNNING) {
    if (r.eta_s() > 0.0) {  // 0: not measured yet (just started or resumed)
      const long long s = std::llround(r.eta_s());
      line +=
          ", ETA " +
          (s >= 3600 ? std::to_string(s / 3600) + " h " + std::to_string((s % 3600) / 60) + " min"
           : s >= 60 ? std::to_string(s / 60) + " min " + std::to_string(s % 60) + " s"
                     : std::to_string(s) + " s");
    } else {
      line += ", ETA not yet measured";
    }
  }
  line += " (attempt " + std::to_string(r.attempts());
  try {
    if (!r.summary_json().empty()) {
      const nlohmann::json j = nlohmann::json::parse(r.summary_json());
      if (j.contains("resumed_from") && j["resumed_from"].contains("fraction")) {
        char at[64];
        std::snprintf(at, sizeof at, ", resumed at %.0f %%",
                      100.0 * j["resumed_from"]["fraction"].get<double>());
        line += at;
      }
    }
  } catch (const std::exception&) {
  }
  line += ")";
  if (!r.error().empty()) line += ": " + r.error();
  return line;
}

// A recomputation's state as JSON, with its status line on stderr; --watch: a line per update of
// WatchRecomputation until it ends (no deadline), then the last state as JSON.
int recomputation(const Call& c) {
  auto stub = v1::RecomputationService::NewStub(c.channel);
  const std::string name = c.args.positional(1, "NAME (recomputations/{id})");
  if (c.args.has("watch")) {
    v1::WatchRecomputationRequest req;
    req.set_name(name);
    grpc::ClientContext ctx;
    if (!c.token.empty()) ctx.AddMetadata("authorization", "Bearer " + c.token);
    auto reader = stub->WatchRecomputation(&ctx, req);
    v1::Recomputation update, last;
    while (reader->Read(&update)) {
      std::cerr << statusLine(update) << std::endl;
      last = update;
    }
    const grpc::Status s = reader->Finish();
    if (s.ok()) std::cout << toJson(last) << "\n";
    return report(s);
  }
  v1::GetRecomputationRequest req;
  req.set_name(name);
  v1::Recomputation resp;
  grpc::ClientContext ctx;
  c.prepare(ctx);
  const grpc::Status s = stub->GetRecomputation(&ctx, req, &resp);
  if (s.ok()) {
    std::cerr << statusLine(resp) << "\n";
    std::cout << toJson(resp) << "\n";
  }
  return report(s);
}

// Finished recomputations as calibration samples: one summary.json per job, for
// `annulus calibrate --add-runs DIR`.
int exportRuns(const Call& c) {
  const std::filesystem::path dir = c.args.require("out");
  std::filesystem::create_directories(dir);
  auto stub = v1::RecomputationService::NewStub(c.channel);
  std::string page;
  int written = 0;
  do {
    v1::ListRecomputationsRequest req;
    req.set_state(v1::RECOMPUTATION_STATE_SUCCEEDED);
    req.set_page_size(200);
    req.set_page_token(page);
    v1::ListRecomputationsResponse resp;
    grpc::ClientContext ctx;
    c.prepare(ctx);
    const grpc::Status s = stub->ListRecomputations(&ctx, req, &resp);
    if (!s.ok()) return report(s);
    for (const auto& r : resp.recomputations()) {
      std::string id = r.name().substr(r.name().find('/') + 1);
      std::ofstream(dir / (id + ".json")) << r.summary_json() << "\n";
      ++written;
    }
    page = resp.next_page_token();
  } while (!page.empty());
  std::cout << "wrote " << written << " finished recomputations to " << dir.string()
            << " (use: annulus calibrate CONFIG --add-runs " << dir.string() << ")\n";
  return kExitOk;
}

int run(const Args& args) {
  const std::string action = args.positional(
      0,
      "ACTION (predict|health|models|reload|torque-drag|loadgen|recompute|recomputation|"
      "export-runs)");
  const std::string target = args.value("target").value_or("127.0.0.1:50051");
  const Call c{args, target, grpc::CreateChannel(target, grpc::InsecureChannelCredentials()),
               clientToken(args)};
  static const std::map<std::string, int (*)(const Call&)> actions = {
      {"predict", predict},        {"health", health},
      {"models", models},          {"reload", reload},
      {"torque-drag", torqueDrag}, {"loadgen", loadgen},
      {"recompute", recompute},    {"recomputation", recomputation},
      {"export-runs", exportRuns}};
  if (const auto it = actions.find(action); it != actions.end()) return it->second(c);
  throw InputError("ACTION",
                   "'" + action +
                       "' is not one of predict, health, models, reload, torque-drag, loadgen, "
                       "recompute, recomputation, export-runs");
}

const Registrar reg{Command{
    "client",
    "annulus client predict|health|models|reload|torque-drag WELL.yaml|loadgen|recompute|"
    "recomputation NAME [--watch]|export-runs "
    "[--target ADDR] [--set KEY=VALUE ...] [--strict] [--path MODEL.json] [--rate N] [--duration "
    "S] "
    "[--channels N] [--json] [--out DIR] [--scenario FILE] [--fidelity F] [--fluid-model M] "
    "[--request-id ID] [--operation OP] [--bit-depth M] [--profiles]",
    "calls a running annulus server; every call sends the bearer token: $ANNULUS_TOKEN, "
    "--token-file FILE, or the server's DATA_DIR/token (--data-dir, default ./var); "
    "loadgen: open-loop "
    "Predict load at --rate per second, latency p50/p99/p99.9; torque-drag: the server's "
    "TorqueDrag of a well file (--operation pick_up|slack_off|..., --bit-depth, --profiles); "
    "recomputation: the job as JSON and a status line with its progress and ETA on stderr "
    "(--watch: a line per update until it ends); export-runs: every SUCCEEDED "
    "recomputation's summary.json into --out, for `annulus calibrate --add-runs`",
    {"target", "set", "path", "rate", "duration", "channels", "service", "out", "scenario",
     "fidelity", "fluid-model", "request-id", "token-file", "data-dir", "operation", "bit-depth"},
    {"strict", "json", "profiles", "watch"},
    run}};

}  // namespace
}  // namespace annulus::cli
#endif
