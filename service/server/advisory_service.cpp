#include "server/advisory_service.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "annulus/advisory/friction.hpp"
#include "annulus/advisory/recommend.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/telemetry/pipeline.hpp"
#include "annulus/well/surface_friction.hpp"
#include "server/client_limits.hpp"
#include "server/model_file.hpp"
#include "server/recomputation_service.hpp"
#include "server/reload_worker.hpp"
#include "server/torque_drag_rpc.hpp"
#include "server/validation.hpp"

namespace annulus::server {
namespace {

grpc::ServerUnaryReactor* finish(grpc::CallbackServerContext* ctx, RpcTimer& timer,
                                 const grpc::Status& status) {
  timer.finish(status);
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  reactor->Finish(status);
  return reactor;
}

bool pastDeadline(const grpc::CallbackServerContext& ctx) {
  return ctx.deadline() < std::chrono::system_clock::now();
}

grpc::Status noModel() {
  return {grpc::StatusCode::FAILED_PRECONDITION,
          "no model is loaded; load one with ReloadModel or start the server with --model"};
}

}  // namespace

namespace {
class StreamRefusal final
    : public grpc::ServerBidiReactor<v1::StreamAdvisoriesRequest, v1::Advisory> {
 public:
  explicit StreamRefusal(const grpc::Status& s) { Finish(s); }
  void OnDone() override { delete this; }
};
}  // namespace

AdvisoryServiceImpl::AdvisoryServiceImpl(ModelStore& store, Metrics& metrics,
                                         const ServerConfig& config, ClientLimiter& limiter,
                                         ReloadWorker& reloads)
    : store_(store), metrics_(metrics), config_(config), limiter_(limiter), reloads_(reloads) {
  // The rules file is validated at start-up: a broken one is an InputError naming the field.
  if (!config_.rulesPath.empty() && std::filesystem::exists(config_.rulesPath))
    rules_ =
        std::make_shared<const advisory::RuleSet>(advisory::RuleSet::fromFile(config_.rulesPath));
  // So is the well: a bad one is an InputError naming `well` and the entry.
  if (!config_.wellPath.empty()) {
    try {
      well_ = std::make_shared<const well::Well>(well::loadWellFile(config_.wellPath));
    } catch (const InputError& e) {
      std::vector<InputProblem> named;
      for (const InputProblem& p : e.problems())
        named.push_back({"well (" + config_.wellPath + "): " + p.path, p.message});
      throw InputError(named);
    }
  }
  // StreamAdvisories (method 2 of the service) is admitted here first: the token when every call
  // needs one, and the per-client limit of concurrent streams; then the telemetry reactor runs.
  MarkMethodCallback(
      2, new grpc::internal::CallbackBidiHandler<v1::StreamAdvisoriesRequest, v1::Advisory>(
             [this](grpc::CallbackServerContext* ctx)
                 -> grpc::ServerBidiReactor<v1::StreamAdvisoriesRequest, v1::Advisory>* {
               if (grpc::Status auth = authorize(*ctx, false); !auth.ok())
                 return new StreamRefusal(auth);
               if (!limiter_.acquire(static_cast<grpc::ServerContextBase*>(ctx),
                                     ClientLimiter::Kind::Stream, ctx->peer()))
                 return new StreamRefusal(
                     {grpc::StatusCode::RESOURCE_EXHAUSTED,
                      "too many concurrent StreamAdvisories calls from this client (at most " +
                          std::to_string(config_.maxStreamsPerClient) + ")"});
               return StreamAdvisories(ctx);
             }));
}

grpc::Status AdvisoryServiceImpl::authorize(const grpc::CallbackServerContext& ctx,
                                            bool mutating) const {
  return authorizeCall(ctx, config_.auth, config_.bearerToken, mutating);
}

grpc::Status AdvisoryServiceImpl::admit(const grpc::CallbackServerContext& ctx) const {
  if (grpc::Status auth = authorize(ctx, false); !auth.ok()) return auth;
  if (pastDeadline(ctx))
    return {grpc::StatusCode::DEADLINE_EXCEEDED, "deadline passed before the call was handled"};
  return grpc::Status::OK;
}

grpc::Status AdvisoryServiceImpl::predictOn(const LoadedModel& model, const OperatingPoint& point,
                                            bool strict, v1::Prediction* out) {
  const auto start = std::chrono::steady_clock::now();
  Prediction p;
  try {
    p = model.advisor->predict(point);
  } catch (const InputError& e) {
    return invalidArgument(e);
  } catch (const std::exception& e) {
    return {grpc::StatusCode::INTERNAL, std::string("prediction failed: ") + e.what()};
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (const std::string bad = firstNonFiniteField(p); !bad.empty())
    return {grpc::StatusCode::INTERNAL,
            "the model produced a non-finite " + bad + " at this point; no answer is sent"};
  metrics_.recordPrediction(p, seconds);
  if (strict && !p.inEnvelope) {
    std::vector<InputProblem> problems;
    for (const std::string& s : p.outOfEnvelope) problems.push_back({"point", s});
    return statusWithViolations(grpc::StatusCode::OUT_OF_RANGE,
                                "operating point outside the calibrated envelope of model " +
                                    p.modelName + " " + p.modelVersion,
                                problems);
  }
  toProto(p, out);
  return grpc::Status::OK;
}

grpc::ServerUnaryReactor* AdvisoryServiceImpl::Predict(grpc::CallbackServerContext* ctx,
                                                       const v1::PredictRequest* req,
                                                       v1::PredictResponse* resp) {
  RpcTimer timer(metrics_.predict);
  if (grpc::Status refused = admit(*ctx); !refused.ok()) return finish(ctx, timer, refused);
  ProblemList problems;
  if (!req->has_point()) problems.add("point", "is required");
  const OperatingPoint point = toOperatingPoint(req->point(), "point.", problems);
  if (!problems.empty())
    return finish(ctx, timer, invalidArgument(InputError(problems.problems())));
  // The call keeps the model it started with, even if a reload swaps it meanwhile.
  const std::shared_ptr<const LoadedModel> model = store_.current();
  if (!model) return finish(ctx, timer, noModel());
  return finish(ctx, timer,
                predictOn(*model, point, req->strict_envelope(), resp->mutable_prediction()));
}

namespace {

v1::RiskLevel riskToProto(RiskLevel level) {
  v1::Prediction tmp;
  Prediction p;
  p.risk.level = level;
  toProto(p, &tmp);
  return tmp.resonance().level();
}

// The rig limits of a Recommend: with a `controllable` list only the listed setpoints move, each
// within its band; the others are held at the point's value. Without one, the defaults.
advisory::RigLimits limitsOf(const v1::RecommendRequest& req, const OperatingPoint& point,
                             ProblemList& problems) {
  advisory::RigLimits limits;
  if (req.controllable_size() == 0) return limits;
  // Four setpoints exist: a longer list is refused as a whole, before any per-entry work (a
  // list of 100,000 would otherwise build as many problems only to throw most away).
  constexpr int kMaxControllable = 16;
  if (req.controllable_size() > kMaxControllable) {
    problems.add("controllable", "has " + std::to_string(req.controllable_size()) +
                                     " entries; at most " + std::to_string(kMaxControllable) +
                                     " (one per setpoint: rotary_speed_rpm, flow_rate_L_min, "
                                     "kinematic_viscosity_m2_s, density_kg_m3)");
    return limits;
  }
  limits.rotarySpeed_rpm = {point.rotarySpeed_rpm, point.rotarySpeed_rpm};
  limits.flowRate_L_min = {point.flowRate_L_min, point.flowRate_L_min};
  limits.kinematicViscosity_m2_s = {point.kinematicViscosity_m2_s, point.kinematicViscosity_m2_s};
  limits.density_kg_m3 = {point.density_kg_m3, point.density_kg_m3};
  for (int i = 0; i < req.controllable_size(); ++i) {
    const v1::SetpointBound& b = req.controllable(i);
    const std::string path = "controllable[" + std::to_string(i) + "]";
    const std::string& name = b.setpoint();
    advisory::Range* range = name == "rotary_speed_rpm"           ? &limits.rotarySpeed_rpm
                             : name == "flow_rate_L_min"          ? &limits.flowRate_L_min
                             : name == "kinematic_viscosity_m2_s" ? &limits.kinematicViscosity_m2_s
                             : name == "density_kg_m3"            ? &limits.density_kg_m3
                                                                  : nullptr;
    if (range == nullptr) {
      std::string message = "'";
      message.append(shorten(name, 64));
      message.append(
          "' is not controllable; one of rotary_speed_rpm, flow_rate_L_min, "
          "kinematic_viscosity_m2_s, density_kg_m3");
      problems.add(path + ".setpoint", message);
      continue;
    }
    const bool finite = problems.requireFinite(path + ".min", b.min()) &
                        problems.requireFinite(path + ".max", b.max());
    if (finite && (b.min() < 0 || b.max() < b.min()))
      problems.add(path, "needs 0 <= min <= max, got [" + formatNumber(b.min()) + ", " +
                             formatNumber(b.max()) + "]");
    *range = {b.min(), b.max()};
  }
  return limits;
}

// The engine names the recommendation's inputs `current.*` and `limits.*`; the request calls
// them `point.*` and `controllable`.
std::vector<InputProblem> inRequestTerms(const std::vector<InputProblem>& problems) {
  std::vector<InputProblem> out;
  for (const InputProblem& p : problems) {
    std::string path = p.path;
    if (path.rfind("current.", 0) == 0)
      path = "point." + path.substr(8);
    else if (path.rfind("limits.", 0) == 0)
      path = "controllable(" + path.substr(7) + ")";
    out.push_back({path, p.message});
  }
  return out;
}

}  // namespace

std::pair<double, double> envelopeOf(const ModelInfo& info, const std::string& input,
                                     std::pair<double, double> fallback) {
  for (const auto& [name, range] : info.envelope)
    if (name == input) return range;
  return fallback;
}

grpc::ServerUnaryReactor* AdvisoryServiceImpl::Recommend(grpc::CallbackServerContext* ctx,
                                                         const v1::RecommendRequest* req,
                                                         v1::RecommendResponse* resp) {
  RpcTimer timer(metrics_.recommend);
  if (grpc::Status refused = admit(*ctx); !refused.ok()) return finish(ctx, timer, refused);
  ProblemList problems;
  const OperatingPoint point = toOperatingPoint(req->point(), "point.", problems);
  advisory::RecommendRequest r;
  r.current = point;
  r.limits = limitsOf(*req, point, problems);
  problems.requireRange("max_deviation_angle_deg", req->max_deviation_angle_deg(), 0.0, 180.0,
                        "deg");
  if (!problems.empty())
    return finish(ctx, timer, invalidArgument(InputError(problems.problems())));
  const auto model = store_.current();
  if (!model) return finish(ctx, timer, noModel());
  r.limits.maxAbsDeviationAngle_deg = req->max_deviation_angle_deg();
  advisory::Recommendation rec;
  try {
    rec = model->advisor->recommend(r, rules_.get());
  } catch (const InputError& e) {
    return finish(ctx, timer, invalidArgument(InputError(inRequestTerms(e.problems()))));
  } catch (const std::exception& e) {
    return finish(ctx, timer,
                  {grpc::StatusCode::INTERNAL, std::string("recommendation failed: ") + e.what()});
  }
  for (const Prediction* p : {&rec.currentPrediction, &rec.bestPrediction})
    if (const std::string bad = firstNonFiniteField(*p); !bad.empty())
      return finish(ctx, timer,
                    {grpc::StatusCode::INTERNAL, "the model produced a non-finite " + bad});
  toProto(rec.currentPrediction, resp->mutable_current());
  std::string reason;
  for (const std::string& s : rec.reasons) {
    if (!reason.empty()) reason.push_back(' ');
    reason.append(s);
  }
  for (const advisory::RuleAdvice& a : rec.rules) {
    v1::StrategyAdvice* out = resp->add_strategies();
    out->set_id(a.id);
    out->set_title(a.title);
    out->set_severity(a.severity);
    out->set_action(a.action);
    out->set_rationale(a.rationale);
    out->set_source(a.source);
    for (const std::string& m : a.matched) out->add_matched(m);
  }
  for (const advisory::SingleChange& c : rec.singleChanges) {
    v1::Recommendation* out = resp->add_recommendations();
    out->set_setpoint(c.setpoint);
    out->set_current_value(c.from);
    out->set_recommended_value(c.to);
    out->mutable_expected_friction_torque_nm()->set_mean(rec.bestPrediction.frictionTorque_Nm.mean);
    out->mutable_expected_friction_torque_nm()->set_std(rec.bestPrediction.frictionTorque_Nm.std);
    out->mutable_expected_tree_j()->set_mean(rec.bestPrediction.tree_J.mean);
    out->mutable_expected_tree_j()->set_std(rec.bestPrediction.tree_J.std);
    out->set_expected_risk(riskToProto(rec.bestPrediction.risk.level));
    out->set_reason(reason);
  }
  return finish(ctx, timer, grpc::Status::OK);
}

grpc::ServerUnaryReactor* AdvisoryServiceImpl::EstimateFriction(
    grpc::CallbackServerContext* ctx, const v1::EstimateFrictionRequest* req,
    v1::EstimateFrictionResponse* resp) {
  RpcTimer timer(metrics_.estimateFriction);
  if (grpc::Status refused = admit(*ctx); !refused.ok()) return finish(ctx, timer, refused);
  ProblemList problems;
  const OperatingPoint point = toOperatingPoint(req->point(), "point.", problems);
  problems.requireRange("measured_torque_Nm", req->measured_torque_nm(), 0.0, 1e6, "N m");
  if (well_)
    problems.requireRange("bit_depth_m", req->bit_depth_m(), 0.0, well_->holeBottom_m(), "m");
  if (!problems.empty())
    return finish(ctx, timer, invalidArgument(InputError(problems.problems())));
  const auto model = store_.current();
  if (!model) return finish(ctx, timer, noModel());
  if (well_) return finish(ctx, timer, estimateWellFriction(*model, *req, point, resp));
  advisory::FrictionMeasurement m;
  m.point = point;
  // The proto's measured torque is already net of the bit torque (no bit term here).
  m.surfaceTorque_Nm = req->measured_torque_nm();
  advisory::FrictionEstimate e;
  try {
    e = model->advisor->estimateFriction(m);
  } catch (const InputError& err) {
    return finish(ctx, timer, invalidArgument(err));
  } catch (const std::exception& err) {
    return finish(
        ctx, timer,
        {grpc::StatusCode::INTERNAL, std::string("friction estimate failed: ") + err.what()});
  }
  if (!std::isfinite(e.frictionCoefficient) || !std::isfinite(e.lower95) ||
      !std::isfinite(e.upper95))
    return finish(ctx, timer, {grpc::StatusCode::INTERNAL, "the friction estimate is not finite"});
  resp->mutable_friction_coefficient()->set_mean(e.frictionCoefficient);
  // 95 % interval -> 1 sigma (normal approximation).
  resp->mutable_friction_coefficient()->set_std((e.upper95 - e.lower95) / (2.0 * 1.959964));
  resp->set_at_bound(e.atBound);
  resp->set_note(std::string(telemetry::kNoWellNote) + "; " + e.note);
  OperatingPoint at = point;
  at.frictionCoefficient = e.frictionCoefficient;
  return finish(ctx, timer, predictOn(*model, at, false, resp->mutable_at_estimate()));
}

// EstimateFriction with the server's well: the engine's whole-well estimate (the path the telemetry
// pipeline takes), the torque off bottom (or drilling with the bit torque already removed).
grpc::Status AdvisoryServiceImpl::estimateWellFriction(const LoadedModel& model,
                                                       const v1::EstimateFrictionRequest& req,
                                                       const OperatingPoint& point,
                                                       v1::EstimateFrictionResponse* resp) {
  well::SurfaceQuery q;
  q.kind = point.feedForce_N > 0.0 ? well::OperationKind::Drilling
                                   : well::OperationKind::RotatingOffBottom;
  q.bitDepth_m = req.bit_depth_m() > 0.0 ? req.bit_depth_m() : well_->bitDepth_m;
  q.rotarySpeed_rpm = point.rotarySpeed_rpm;
  q.weightOnBit_N = point.feedForce_N;
  q.conditions = point;
  const double measured = req.measured_torque_nm();
  well::SurfaceFrictionEstimate e;
  try {
    e = well::estimateSurfaceFriction(*well_, model.advisor.get(), q, measured,
                                      well::measurementSigma(measured, 0.0, 1.0));
  } catch (const InputError& err) {
    return invalidArgument(err);
  } catch (const std::exception& err) {
    return {grpc::StatusCode::INTERNAL, std::string("friction estimate failed: ") + err.what()};
  }
  if (!std::isfinite(e.friction) || !std::isfinite(e.sigma))
    return invalidArgument(
        InputError("bit_depth_m", "the surface torque at bit depth " + formatNumber(q.bitDepth_m) +
                                      " m does not depend on the friction of the hole at the bit"));
  resp->mutable_friction_coefficient()->set_mean(e.friction);
  resp->mutable_friction_coefficient()->set_std(e.sigma);
  resp->set_at_bound(e.atBound);
  resp->set_note(e.note);
  resp->set_well_name(well_->name);
  resp->set_bit_depth_m(q.bitDepth_m);
  resp->set_expected_surface_torque_nm(e.expected.surfaceTorque_Nm);
  resp->set_hole(e.openHole ? "open" : "cased");
  OperatingPoint at = point;
  at.frictionCoefficient = e.friction;
  return predictOn(model, at, false, resp->mutable_at_estimate());
}

grpc::ServerUnaryReactor* AdvisoryServiceImpl::TorqueDrag(grpc::CallbackServerContext* ctx,
                                                          const v1::TorqueDragRequest* req,
                                                          v1::TorqueDragResponse* resp) {
  RpcTimer timer(metrics_.torqueDrag);
  if (grpc::Status refused = admit(*ctx); !refused.ok()) return finish(ctx, timer, refused);
  // Without a model the whole string is soft-string; with one, the call keeps the model it
  // started with even if a reload swaps it meanwhile.
  const std::shared_ptr<const LoadedModel> model = store_.current();
  return finish(ctx, timer, torqueDrag(*req, model.get(), resp));
}

grpc::ServerUnaryReactor* AdvisoryServiceImpl::ListModels(grpc::CallbackServerContext* ctx,
                                                          const v1::ListModelsRequest*,
                                                          v1::ListModelsResponse* resp) {
  RpcTimer timer(metrics_.listModels);
  if (grpc::Status auth = authorize(*ctx, false); !auth.ok()) return finish(ctx, timer, auth);
  if (const auto model = store_.current()) {
    v1::ModelInfo* info = resp->add_models();
    toProto(model->info, info);
    info->set_active(true);
    info->set_loaded_at(model->loadedAt);
  }
  return finish(ctx, timer, grpc::Status::OK);
}

grpc::ServerUnaryReactor* AdvisoryServiceImpl::GetModel(grpc::CallbackServerContext* ctx,
                                                        const v1::GetModelRequest* req,
                                                        v1::ModelInfo* resp) {
  RpcTimer timer(metrics_.getModel);
  if (grpc::Status auth = authorize(*ctx, false); !auth.ok()) return finish(ctx, timer, auth);
  const auto model = store_.current();
  if (!model) return finish(ctx, timer, noModel());
  if (!req->name().empty() && req->name() != model->info.name)
    return finish(
        ctx, timer,
        {grpc::StatusCode::NOT_FOUND, "no model named '" + req->name().substr(0, 200) +
                                          "'; the active model is '" + model->info.name + "'"});
  toProto(model->info, resp);
  resp->set_active(true);
  resp->set_loaded_at(model->loadedAt);
  return finish(ctx, timer, grpc::Status::OK);
}

std::shared_ptr<const LoadedModel> AdvisoryServiceImpl::activate(const std::string& path) {
  std::string text;
  try {
    text = readRegularFile(path, config_.maxModelBytes);
  } catch (const ModelFileError& e) {
    metrics_.recordReload(false);
    throw InputError("model", "'" + path + "' " + e.reason());
  }
  return activateText(path, text);
}

std::shared_ptr<const LoadedModel> AdvisoryServiceImpl::activateText(const std::string& path,
                                                                     const std::string& text) {
  std::shared_ptr<const LoadedModel> loaded;
  try {
    auto advisor = std::make_shared<const Advisor>(rom::Model::loadText(text, path));
    loaded = store_.install(std::move(advisor), path);
  } catch (...) {
    metrics_.recordReload(false);
    throw;
  }
  metrics_.recordReload(true);
  metrics_.setActiveModel(loaded->info.name, loaded->info.version);
  // Remembered so that a restart without --model serves the model last activated.
  if (!config_.dataDir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(config_.dataDir, ec);
    std::ofstream(std::filesystem::path(config_.dataDir) / "active-model")
        << std::filesystem::absolute(path).string() << "\n";
  }
  return loaded;
}

grpc::Status AdvisoryServiceImpl::reloadNow(const std::string& requested,
                                            const std::shared_ptr<const LoadedModel>& before,
                                            v1::ReloadModelResponse* resp) {
  // The client learns the path it sent and the class of the problem, never the file's contents
  // (the JSON parser quotes what it last read; a validation message quotes values).
  auto rejected = [&](const std::string& reason) {
    return statusWithViolations(grpc::StatusCode::INVALID_ARGUMENT,
                                "model file '" + shorten(requested, 200) + "' rejected (" + reason +
                                    "), the active model is unchanged",
                                {{"path", reason}});
  };
  std::string resolved, text;
  try {
    resolved = confineToDirectory(requested, config_.modelsDir);
    text = readRegularFile(resolved, config_.maxModelBytes);
  } catch (const ModelFileError& e) {
    metrics_.recordReload(false);
    return rejected(e.reason());
  }
  try {
    const auto loaded = activateText(resolved, text);
    toProto(loaded->info, resp->mutable_model());
    resp->mutable_model()->set_active(true);
    resp->mutable_model()->set_loaded_at(loaded->loadedAt);
    resp->set_previous_version(before ? before->info.version : "");
    return grpc::Status::OK;
  } catch (const InputError& e) {
    const bool json =
        e.problems().size() == 1 && e.problems().front().message.rfind("not valid JSON", 0) == 0;
    return rejected(json ? "not valid JSON"
                         : "not a valid annulus model artifact: " +
                               std::to_string(e.problems().size()) + " problem(s)");
  } catch (const std::exception&) {
    return rejected("not a valid annulus model artifact");
  }
}

grpc::ServerUnaryReactor* AdvisoryServiceImpl::ReloadModel(grpc::CallbackServerContext* ctx,
                                                           const v1::ReloadModelRequest* req,
                                                           v1::ReloadModelResponse* resp) {
  // Answered from the reload thread (server/reload_worker.hpp); the gRPC thread returns at once.
  auto timer = std::make_shared<RpcTimer>(metrics_.reloadModel);
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  auto done = [timer, reactor](const grpc::Status& s) {
    timer->finish(s);
    reactor->Finish(s);
  };
  if (grpc::Status auth = authorize(*ctx, true); !auth.ok()) {
    done(auth);
    return reactor;
  }
  const auto before = store_.current();
  std::string path = req->path();
  if (path.empty()) {
    if (!before) {
      done(invalidArgument(InputError("path", "is required: no model is loaded to reload")));
      return reactor;
    }
    path = before->info.path;
  }
  const bool posted =
      reloads_.post({[this, path, before, resp, done] { done(reloadNow(path, before, resp)); },
                     [done] {
                       done({grpc::StatusCode::UNAVAILABLE,
                             "the server is stopping; the model was not reloaded"});
                     }});
  if (!posted)
    done({grpc::StatusCode::RESOURCE_EXHAUSTED, "other reloads are waiting; try again later"});
  return reactor;
}

}  // namespace annulus::server
