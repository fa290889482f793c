#pragma once
// Reading a model file a client named (ReloadModel). The server may run with more rights than the
// client, so the path is confined to the models directory, only a regular file is read (a FIFO
// would block, a device never ends, /proc lies about sizes), the size is capped, and what goes
// back to the client names the path and the class of the problem, never the file's contents.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace annulus::server {

class ModelFileError : public std::runtime_error {
 public:
  ModelFileError(std::string path, std::string reason)
      : std::runtime_error(path + ": " + reason),
        path_(std::move(path)),
        reason_(std::move(reason)) {}
  const std::string& path() const { return path_; }
  const std::string& reason() const { return reason_; }  // e.g. "not a regular file"

 private:
  std::string path_, reason_;
};

// `requested` made absolute with symbolic links resolved; ModelFileError "outside the models
// directory" unless it lies under `modelsDir` (also resolved). Empty modelsDir: no confinement.
std::string confineToDirectory(const std::string& requested, const std::string& modelsDir);

// The whole file, opened without blocking and without following a final symbolic link; throws
// ModelFileError "does not exist", "not a regular file", "larger than the N-byte limit" or
// "cannot be read".
std::string readRegularFile(const std::string& path, std::size_t maxBytes);

}  // namespace annulus::server
