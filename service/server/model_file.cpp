#include "server/model_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>

namespace annulus::server {

std::string confineToDirectory(const std::string& requested, const std::string& modelsDir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(fs::absolute(requested, ec), ec);
  if (ec) throw ModelFileError(requested, "cannot be resolved");
  if (modelsDir.empty()) return resolved.string();
  const fs::path dir = fs::weakly_canonical(fs::absolute(modelsDir, ec), ec);
  if (ec) throw ModelFileError(requested, "outside the models directory");
  // Component-wise prefix test: /srv/models-old is not under /srv/models.
  auto d = dir.begin();
  auto r = resolved.begin();
  for (; d != dir.end(); ++d, ++r)
    if (r == resolved.end() || *d != *r)
      throw ModelFileError(requested, "outside the models directory");
  if (r == resolved.end()) throw ModelFileError(requested, "not a regular file");
  return resolved.string();
}

std::string readRegularFile(const std::string& path, std::size_t maxBytes) {
  // O_NONBLOCK: opening a FIFO with no writer returns at once instead of waiting for one.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    if (errno == ENOENT || errno == ENOTDIR) throw ModelFileError(path, "does not exist");
    if (errno == ELOOP) throw ModelFileError(path, "not a regular file");
    throw ModelFileError(path, "cannot be read");
  }
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw ModelFileError(path, "cannot be read");
  if (!S_ISREG(st.st_mode)) throw ModelFileError(path, "not a regular file");
  const std::string limit = "larger than the " + std::to_string(maxBytes) + "-byte limit";
  if (static_cast<std::size_t>(st.st_size) > maxBytes) throw ModelFileError(path, limit);
  // Back to blocking reads for a regular file; read at most one byte past the cap (the size may
  // change while we read).
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  std::string text;
  text.resize(static_cast<std::size_t>(st.st_size) + 1);
  std::size_t got = 0;
  for (;;) {
    if (got == text.size()) {
      if (text.size() > maxBytes) throw ModelFileError(path, limit);
      text.resize(std::min(maxBytes + 1, 2 * text.size()));
    }
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw ModelFileError(path, "cannot be read");
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  if (got > maxBytes) throw ModelFileError(path, limit);
  text.resize(got);
  return text;
}

}  // namespace annulus::server
