// annulus.v1.RecomputationService as far as this server goes: the API is registered (reflection
// shows it, mutating calls check the bearer token), and every call says plainly that the job
// system is not wired into this server yet, instead of pretending to queue work.
#include "server/recomputation_service.hpp"

namespace annulus::server {
namespace {

grpc::ServerUnaryReactor* unimplemented(grpc::CallbackServerContext* ctx, const char* method) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  reactor->Finish({grpc::StatusCode::UNIMPLEMENTED,
                   std::string(method) +
                       ": recomputation jobs are not wired into this server build; run the full "
                       "solver with `annulus simulate SCENARIO.yaml --out DIR`"});
  return reactor;
}

}  // namespace

RecomputationServiceImpl::RecomputationServiceImpl(const ServerConfig& config) : config_(config) {}

grpc::Status RecomputationServiceImpl::authorize(const grpc::CallbackServerContext& ctx) const {
  return checkBearerToken(ctx, config_.bearerToken);
}

grpc::ServerUnaryReactor* RecomputationServiceImpl::SubmitRecomputation(
    grpc::CallbackServerContext* ctx, const v1::SubmitRecomputationRequest*, v1::Recomputation*) {
  if (grpc::Status auth = authorize(*ctx); !auth.ok()) {
    grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
    reactor->Finish(auth);
    return reactor;
  }
  return unimplemented(ctx, "SubmitRecomputation");
}

grpc::ServerUnaryReactor* RecomputationServiceImpl::GetRecomputation(
    grpc::CallbackServerContext* ctx, const v1::GetRecomputationRequest*, v1::Recomputation*) {
  return unimplemented(ctx, "GetRecomputation");
}

grpc::ServerUnaryReactor* RecomputationServiceImpl::ListRecomputations(
    grpc::CallbackServerContext* ctx, const v1::ListRecomputationsRequest*,
    v1::ListRecomputationsResponse*) {
  return unimplemented(ctx, "ListRecomputations");
}

grpc::ServerUnaryReactor* RecomputationServiceImpl::CancelRecomputation(
    grpc::CallbackServerContext* ctx, const v1::CancelRecomputationRequest*, v1::Recomputation*) {
  if (grpc::Status auth = authorize(*ctx); !auth.ok()) {
    grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
    reactor->Finish(auth);
    return reactor;
  }
  return unimplemented(ctx, "CancelRecomputation");
}

grpc::ServerWriteReactor<v1::Recomputation>* RecomputationServiceImpl::WatchRecomputation(
    grpc::CallbackServerContext*, const v1::WatchRecomputationRequest*) {
  class Refusal final : public grpc::ServerWriteReactor<v1::Recomputation> {
   public:
    Refusal() {
      Finish({grpc::StatusCode::UNIMPLEMENTED,
              "WatchRecomputation: recomputation jobs are not wired into this server build"});
    }
    void OnDone() override { delete this; }
  };
  return new Refusal;
}

}  // namespace annulus::server
