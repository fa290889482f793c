#include "server/auth.hpp"

#include <fcntl.h>
#include <grpcpp/server_context.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <random>
#include <string_view>

#include "annulus/core/error.hpp"

namespace annulus::server {
namespace {

// No early exit, so that the response time does not tell how much of a token matched.
bool constantTimeEquals(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  return diff == 0;
}

std::string stripLineEnd(std::string t) {
  const auto eol = t.find_first_of("\r\n");
  if (eol != std::string::npos) t.erase(eol);
  while (!t.empty() && (t.back() == ' ' || t.back() == '\t')) t.pop_back();
  return t;
}

}  // namespace

const char* toString(AuthMode mode) {
  switch (mode) {
    case AuthMode::None:
      return "none";
    case AuthMode::Mutating:
      return "mutating";
    case AuthMode::All:
      return "all";
  }
  return "?";
}

std::optional<AuthMode> authModeFromString(const std::string& name) {
  for (AuthMode m : {AuthMode::None, AuthMode::Mutating, AuthMode::All})
    if (name == toString(m)) return m;
  return std::nullopt;
}

grpc::Status checkBearerToken(const grpc::CallbackServerContext& ctx, const std::string& token) {
  if (token.empty()) return grpc::Status::OK;
  const auto& md = ctx.client_metadata();
  const auto it = md.find("authorization");
  if (it == md.end())
    return {grpc::StatusCode::UNAUTHENTICATED,
            "this call needs metadata 'authorization: Bearer <token>' (the server's token file is "
            "<data_dir>/token unless --token-file names another)"};
  const std::string_view value(it->second.data(), it->second.size());
  constexpr std::string_view kPrefix = "Bearer ";
  if (value.substr(0, kPrefix.size()) != kPrefix ||
      !constantTimeEquals(value.substr(kPrefix.size()), token))
    return {grpc::StatusCode::PERMISSION_DENIED, "the bearer token is not the configured one"};
  return grpc::Status::OK;
}

grpc::Status authorizeCall(const grpc::CallbackServerContext& ctx, AuthMode mode,
                           const std::string& token, bool mutating) {
  if (mode == AuthMode::None || (mode == AuthMode::Mutating && !mutating)) return grpc::Status::OK;
  if (token.empty())
    return {grpc::StatusCode::PERMISSION_DENIED, "the server has no token configured"};
  return checkBearerToken(ctx, token);
}

std::string readTokenFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(what, "cannot read the token file '" + path + "'");
  std::string first;
  std::getline(in, first);
  const std::string token = stripLineEnd(first);
  if (token.empty()) throw InputError(what, "the token file '" + path + "' holds no token");
  return token;
}

std::string tokenFilePath(const std::string& dataDir) {
  return (std::filesystem::path(dataDir.empty() ? "." : dataDir) / "token").string();
}

std::string loadOrCreateToken(const std::string& dataDir, bool* created) {
  const std::string path = tokenFilePath(dataDir);
  if (created) *created = false;
  if (std::filesystem::exists(path)) return readTokenFile(path, "token");
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  std::random_device rd;  // the kernel's entropy source
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (int i = 0; i < 8; ++i) {
    const unsigned v = rd();
    for (int k = 0; k < 8; ++k) token.push_back(kHex[(v >> (4 * k)) & 0xF]);
  }
  // O_EXCL: never overwrite a token another process just wrote; 0600: only the owner reads it.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (errno == EEXIST) return readTokenFile(path, "token");
    throw InputError("data_dir", "cannot create the token file '" + path + "'");
  }
  const std::string line = token + "\n";
  const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  ::close(fd);
  if (!ok) throw InputError("data_dir", "cannot write the token file '" + path + "'");
  if (created) *created = true;
  return token;
}

}  // namespace annulus::server
