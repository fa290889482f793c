#include "annulus/io/atomic_file.hpp"

#include <unistd.h>

#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

namespace annulus::io {

namespace fs = std::filesystem;

void writeFileAtomically(const fs::path& path, std::string_view text,
                         std::optional<fs::perms> permissions) {
  // A temporary of its own per process and thread: two writers of the same file never share one.
  const fs::path tmp = path.string() + ".tmp." + std::to_string(getpid()) + "." +
                       std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw std::runtime_error("cannot write " + path.string());
    }
  }
  std::error_code ec;
  if (permissions) fs::permissions(tmp, *permissions, ec);
  if (!ec) fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
  }
}

}  // namespace annulus::io
