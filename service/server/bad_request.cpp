#include "server/bad_request.hpp"

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace annulus::server {

std::string shorten(const std::string& text, std::size_t maxChars) {
  std::string out;
  const bool cut = text.size() > maxChars;
  std::size_t n = cut ? maxChars : text.size();
  // Do not split a UTF-8 sequence: back up over continuation bytes.
  if (cut)
    while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) --n;
  out.reserve(n + 3);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    out.push_back(c < 0x20 || c == 0x7F ? '?' : static_cast<char>(c));
  }
  if (cut) out += "...";
  return out;
}

std::vector<InputProblem> capViolations(const std::vector<InputProblem>& problems,
                                        const ViolationLimits& limits) {
  std::vector<InputProblem> out;
  std::size_t bytes = 0;
  for (const InputProblem& p : problems) {
    if (out.size() == limits.maxViolations) break;
    InputProblem kept{shorten(p.path, limits.maxFieldChars),
                      shorten(p.message, limits.maxDescriptionChars)};
    bytes += kept.path.size() + kept.message.size();
    if (bytes > limits.maxViolationBytes && !out.empty()) break;
    out.push_back(std::move(kept));
  }
  if (problems.size() > out.size())
    out.push_back({"", "(and " + std::to_string(problems.size() - out.size()) + " more)"});
  return out;
}

grpc::Status statusWithViolations(grpc::StatusCode code, const std::string& summary,
                                  const std::vector<InputProblem>& problems,
                                  const ViolationLimits& limits) {
  const std::vector<InputProblem> kept = capViolations(problems, limits);
  std::string message = shorten(summary, limits.maxMessageChars / 2);
  google::rpc::BadRequest badRequest;
  for (const InputProblem& p : kept) {
    if (message.size() < limits.maxMessageChars) {
      if (!message.empty()) message += "; ";
      message += p.path.empty() ? p.message : p.path + ": " + p.message;
    }
    google::rpc::BadRequest::FieldViolation* v = badRequest.add_field_violations();
    v->set_field(p.path);
    v->set_description(p.message);
  }
  message = shorten(message, limits.maxMessageChars);
  google::rpc::Status details;
  details.set_code(static_cast<int>(code));
  details.set_message(message);
  details.add_details()->PackFrom(badRequest);
  return grpc::Status(code, message, details.SerializeAsString());
}

}  // namespace annulus::server
