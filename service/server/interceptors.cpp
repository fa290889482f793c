#include "server/interceptors.hpp"

#include <google/protobuf/stubs/logging.h>

#include <atomic>
#include <iostream>
#include <mutex>

namespace annulus::server {
namespace {

using grpc::experimental::InterceptionHookPoints;
using grpc::experimental::ServerRpcInfo;

class CallGuard final : public grpc::experimental::Interceptor {
 public:
  CallGuard(ServerRpcInfo* info, Metrics& metrics, ClientLimiter& limiter)
      : info_(info),
        metrics_(metrics),
        limiter_(limiter),
        call_(info->server_context()),
        singleRequest_(info->type() == ServerRpcInfo::Type::UNARY ||
                       info->type() == ServerRpcInfo::Type::SERVER_STREAMING) {}
  ~CallGuard() override { limiter_.release(call_); }

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    // A unary or server-streaming call carries exactly one request: no message after the
    // receive means it did not deserialize.
    if (singleRequest_ &&
        methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_MESSAGE) &&
        methods->GetRecvMessage() == nullptr)
      badBody_ = true;
    if (badBody_ && methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      const std::string method = info_->method() ? info_->method() : "";
      methods->ModifySendStatus(grpc::Status(
          grpc::StatusCode::INVALID_ARGUMENT,
          "the request body is not a valid protobuf encoding of " + method +
              "'s request message (malformed wire data or a string that is not UTF-8)"));
      if (MethodMetrics* m = metrics_.method(method)) {
        m->started();
        m->handled(grpc::StatusCode::INVALID_ARGUMENT, 0.0);
      }
    }
    methods->Proceed();
  }

 private:
  ServerRpcInfo* info_;
  Metrics& metrics_;
  ClientLimiter& limiter_;
  const void* call_;
  bool singleRequest_;
  bool badBody_ = false;
};

void logHandler(google::protobuf::LogLevel level, const char* file, int line,
                const std::string& message) {
  // Parse errors of client data: the client gets INVALID_ARGUMENT, the log nothing.
  const bool clientData =
      message.find("UTF-8") != std::string::npos || message.find("parsing") != std::string::npos;
  if (level == google::protobuf::LOGLEVEL_INFO ||
      (level == google::protobuf::LOGLEVEL_ERROR && clientData))
    return;
  const char* name = level == google::protobuf::LOGLEVEL_WARNING ? "WARNING"
                     : level == google::protobuf::LOGLEVEL_ERROR ? "ERROR"
                                                                 : "FATAL";
  std::cerr << "libprotobuf " << name << " " << file << ":" << line << "] " << message << std::endl;
}

}  // namespace

grpc::experimental::Interceptor* CallGuardFactory::CreateServerInterceptor(ServerRpcInfo* info) {
  return new CallGuard(info, metrics_, limiter_);
}

void quietProtobufParseErrors() {
  static std::once_flag once;
  std::call_once(once, [] { google::protobuf::SetLogHandler(&logHandler); });
}

}  // namespace annulus::server
