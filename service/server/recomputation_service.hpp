#pragma once
// annulus.v1.RecomputationService (proto/annulus/v1/recomputation.proto) on this server.
#include "annulus/v1/recomputation.grpc.pb.h"
#include "server/server.hpp"

namespace annulus::server {

// OK when no token is configured or the call carries `authorization: Bearer <token>`;
// UNAUTHENTICATED without the header, PERMISSION_DENIED with another token.
grpc::Status checkBearerToken(const grpc::CallbackServerContext& ctx, const std::string& token);

class RecomputationServiceImpl final : public v1::RecomputationService::CallbackService {
 public:
  explicit RecomputationServiceImpl(const ServerConfig& config);

  grpc::ServerUnaryReactor* SubmitRecomputation(grpc::CallbackServerContext* ctx,
                                                const v1::SubmitRecomputationRequest* req,
                                                v1::Recomputation* resp) override;
  grpc::ServerUnaryReactor* GetRecomputation(grpc::CallbackServerContext* ctx,
                                             const v1::GetRecomputationRequest* req,
                                             v1::Recomputation* resp) override;
  grpc::ServerUnaryReactor* ListRecomputations(grpc::CallbackServerContext* ctx,
                                               const v1::ListRecomputationsRequest* req,
                                               v1::ListRecomputationsResponse* resp) override;
  grpc::ServerUnaryReactor* CancelRecomputation(grpc::CallbackServerContext* ctx,
                                                const v1::CancelRecomputationRequest* req,
                                                v1::Recomputation* resp) override;
  grpc::ServerWriteReactor<v1::Recomputation>* WatchRecomputation(
      grpc::CallbackServerContext* ctx, const v1::WatchRecomputationRequest* req) override;

 private:
  grpc::Status authorize(const grpc::CallbackServerContext& ctx) const;
  const ServerConfig& config_;
};

}  // namespace annulus::server
