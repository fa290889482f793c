#pragma once
#include <memory>
#include <string>
#include <utility>

#include "annulus/advisory/rules.hpp"
#include "annulus/well/well.hpp"
// annulus.v1.AdvisoryService on the gRPC callback API: unary calls answer on the completion
// thread (a prediction takes microseconds), the telemetry stream is a bidi reactor.
#include "annulus/v1/advisory.grpc.pb.h"
#include "server/metrics.hpp"
#include "server/model_store.hpp"
#include "server/server.hpp"

namespace annulus::server {

class ClientLimiter;
class ReloadWorker;

// The model's calibrated range of one input (ModelInfo.envelope), or the fallback.
std::pair<double, double> envelopeOf(const ModelInfo& info, const std::string& input,
                                     std::pair<double, double> fallback);

class AdvisoryServiceImpl final : public v1::AdvisoryService::CallbackService {
 public:
  AdvisoryServiceImpl(ModelStore& store, Metrics& metrics, const ServerConfig& config,
                      ClientLimiter& limiter, ReloadWorker& reloads);

  grpc::ServerUnaryReactor* Predict(grpc::CallbackServerContext* ctx, const v1::PredictRequest* req,
                                    v1::PredictResponse* resp) override;
  grpc::ServerUnaryReactor* Recommend(grpc::CallbackServerContext* ctx,
                                      const v1::RecommendRequest* req,
                                      v1::RecommendResponse* resp) override;
  grpc::ServerBidiReactor<v1::StreamAdvisoriesRequest, v1::Advisory>* StreamAdvisories(
      grpc::CallbackServerContext* ctx) override;
  grpc::ServerUnaryReactor* EstimateFriction(grpc::CallbackServerContext* ctx,
                                             const v1::EstimateFrictionRequest* req,
                                             v1::EstimateFrictionResponse* resp) override;
  grpc::ServerUnaryReactor* ListModels(grpc::CallbackServerContext* ctx,
                                       const v1::ListModelsRequest* req,
                                       v1::ListModelsResponse* resp) override;
  grpc::ServerUnaryReactor* GetModel(grpc::CallbackServerContext* ctx,
                                     const v1::GetModelRequest* req, v1::ModelInfo* resp) override;
  grpc::ServerUnaryReactor* ReloadModel(grpc::CallbackServerContext* ctx,
                                        const v1::ReloadModelRequest* req,
                                        v1::ReloadModelResponse* resp) override;
  grpc::ServerUnaryReactor* TorqueDrag(grpc::CallbackServerContext* ctx,
                                       const v1::TorqueDragRequest* req,
                                       v1::TorqueDragResponse* resp) override;

  // One prediction on `model`, with metrics; used by Predict and the stream.
  grpc::Status predictOn(const LoadedModel& model, const OperatingPoint& point, bool strict,
                         v1::Prediction* out);
  // Loads `path` (a regular file of at most maxModelBytes) as the active model at server start;
  // InputError on a bad file.
  std::shared_ptr<const LoadedModel> activate(const std::string& path);

  ModelStore& store() { return store_; }
  Metrics& metrics() { return metrics_; }
  // The server's well (config key `well:`), loaded at start-up; null without one.
  std::shared_ptr<const well::Well> well() const { return well_; }

 private:
  grpc::Status authorize(const grpc::CallbackServerContext& ctx, bool mutating) const;
  grpc::Status estimateWellFriction(const LoadedModel& model,
                                    const v1::EstimateFrictionRequest& req,
                                    const OperatingPoint& point,
                                    v1::EstimateFrictionResponse* resp);
  // A read call's admission: authorized and not past its deadline (OK), or the refusal.
  grpc::Status admit(const grpc::CallbackServerContext& ctx) const;
  std::shared_ptr<const LoadedModel> activateText(const std::string& path, const std::string& text);
  // One ReloadModel, on the reload thread: confined to the models directory, bounded in size.
  grpc::Status reloadNow(const std::string& requested,
                         const std::shared_ptr<const LoadedModel>& before,
                         v1::ReloadModelResponse* resp);

  ModelStore& store_;
  Metrics& metrics_;
  const ServerConfig& config_;
  ClientLimiter& limiter_;
  ReloadWorker& reloads_;
  std::shared_ptr<const advisory::RuleSet> rules_;  // null: no rules file
  std::shared_ptr<const well::Well> well_;          // null: no well configured
};

}  // namespace annulus::server
