#pragma once
// One interceptor on every call of the server, for what no handler can see:
// - a request body that is not a valid protobuf message never reaches a handler; gRPC answers
//   UNIMPLEMENTED with an empty message. It becomes INVALID_ARGUMENT saying so, counted in the
//   method's grpc_server_* series like any other refused call;
// - the slot a long-lived call took in the ClientLimiter is given back when the call ends.
#include <grpcpp/support/server_interceptor.h>

#include "server/client_limits.hpp"
#include "server/metrics.hpp"

namespace annulus::server {

class CallGuardFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  CallGuardFactory(Metrics& metrics, ClientLimiter& limiter)
      : metrics_(metrics), limiter_(limiter) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;

 private:
  Metrics& metrics_;
  ClientLimiter& limiter_;
};

// Keeps libprotobuf's parse errors (an invalid UTF-8 string in a request logs one line per call)
// out of the server's log; warnings and fatal errors still go to stderr. Idempotent.
void quietProtobufParseErrors();

}  // namespace annulus::server
