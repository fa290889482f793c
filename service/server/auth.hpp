#pragma once
// Who may call what. By default the mutating calls (ReloadModel, SubmitRecomputation,
// CancelRecomputation) need `authorization: Bearer <token>`; with AuthMode::All every call of the
// annulus services does (health and reflection stay open for load balancers and tools); with
// AuthMode::None nothing does (an operator's explicit opt-out).
#include <grpcpp/support/status.h>

#include <optional>
#include <string>

namespace grpc {
class CallbackServerContext;
}

namespace annulus::server {

enum class AuthMode { None, Mutating, All };
const char* toString(AuthMode mode);  // "none", "mutating", "all"
std::optional<AuthMode> authModeFromString(const std::string& name);

// OK when `token` is empty or the call carries `authorization: Bearer <token>`; UNAUTHENTICATED
// without the header, PERMISSION_DENIED with another token. Compared in constant time.
grpc::Status checkBearerToken(const grpc::CallbackServerContext& ctx, const std::string& token);

// The policy: a mutating call needs the token unless the mode is None; a read-only call needs it
// only with All.
grpc::Status authorizeCall(const grpc::CallbackServerContext& ctx, AuthMode mode,
                           const std::string& token, bool mutating);

// The first line of a token file, without trailing CR, LF and blanks (a file written on Windows
// works). InputError under `what` when the file cannot be read or holds no token.
std::string readTokenFile(const std::string& path, const std::string& what);

// The token file of a data directory: <dataDir>/token.
std::string tokenFilePath(const std::string& dataDir);

// Reads <dataDir>/token, or creates it (mode 0600, 32 random bytes as hex) when it does not exist.
// `created` says which. InputError when the directory or the file cannot be written or read.
std::string loadOrCreateToken(const std::string& dataDir, bool* created = nullptr);

}  // namespace annulus::server
