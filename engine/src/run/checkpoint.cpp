#include "annulus/run/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "annulus/core/binary_io.hpp"
#include "annulus/version.hpp"

namespace annulus::run {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[12] = {'A', 'N', 'N', 'U', 'L', 'U', 'S', '-', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kFormatVersion = 2;

std::string fileName(long long index, int rank) {
  char name[64];
  std::snprintf(name, sizeof name, "ckpt-%06lld.r%d.bin", index, rank);
  return name;
}

// The index of a file of this rank (ckpt-NNNNNN.rR.bin), or -1.
long long indexOf(const fs::path& p, int rank) {
  long long index = -1;
  int r = -1, used = 0;
  const std::string n = p.filename().string();
  if (std::sscanf(n.c_str(), "ckpt-%lld.r%d.bin%n", &index, &r, &used) != 2 || r != rank ||
      used != static_cast<int>(n.size()))
    return -1;
  return index;
}

std::vector<std::pair<long long, fs::path>> filesOf(const fs::path& dir, int rank) {
  std::vector<std::pair<long long, fs::path>> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (const long long i = indexOf(e.path(), rank); i >= 0) files.emplace_back(i, e.path());
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  return files;
}

void fsyncPath(const fs::path& p, int flags) {
  const int fd = ::open(p.c_str(), flags);
  if (fd < 0)
    throw std::runtime_error("checkpoint: cannot open " + p.string() + ": " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0)
    throw std::runtime_error("checkpoint: fsync " + p.string() + ": " + std::strerror(errno));
}

std::string encode(const CheckpointHeader& h, const std::string& payload) {
  core::BinaryWriter w;
  w.bytes(kMagic, sizeof kMagic);
  w.pod(kFormatVersion);
  w.str(h.engineVersion);
  w.str(h.scenarioHash);
  w.pod(h.ranks);
  w.pod(h.rank);
  w.pod(h.index);
  w.pod(h.outputsDone);
  w.pod(h.outputs);
  w.pod(h.time_s);
  w.str(payload);
  const std::uint32_t crc = core::crc32(w.data().data(), w.data().size());
  w.pod(crc);
  return w.data();
}

// Throws std::runtime_error saying what is wrong with the bytes.
Checkpoint decode(const std::string& bytes) {
  if (bytes.size() < sizeof kMagic + 2 * sizeof(std::uint32_t) ||
      std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("not a checkpoint file (or truncated)");
  std::uint32_t crc = 0;
  std::memcpy(&crc, bytes.data() + bytes.size() - sizeof crc, sizeof crc);
  if (core::crc32(bytes.data(), bytes.size() - sizeof crc) != crc)
    throw std::runtime_error("checksum mismatch");
  core::BinaryReader r(bytes.data() + sizeof kMagic, bytes.size() - sizeof kMagic - sizeof crc);
  if (r.get<std::uint32_t>() != kFormatVersion)
    throw std::runtime_error("another checkpoint format version");
  Checkpoint c;
  r.str(c.header.engineVersion);
  r.str(c.header.scenarioHash);
  r.pod(c.header.ranks);
  r.pod(c.header.rank);
  r.pod(c.header.index);
  r.pod(c.header.outputsDone);
  r.pod(c.header.outputs);
  r.pod(c.header.time_s);
  r.str(c.payload);
  if (r.left() != 0) throw std::runtime_error("trailing bytes");
  return c;
}

}  // namespace

std::string engineVersionString() { return std::string(kVersion) + " (" + gitCommit() + ")"; }

fs::path checkpointDirectory(const fs::path& outDir) { return outDir / "checkpoint"; }

void writeCheckpoint(const fs::path& outDir, const CheckpointHeader& h,
                     const std::string& payload) {
  const fs::path dir = checkpointDirectory(outDir);
  fs::create_directories(dir);
  const fs::path file = dir / fileName(h.index, h.rank);
  const fs::path tmp = dir / (file.filename().string() + ".tmp");
  const std::string bytes = encode(h, payload);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw std::runtime_error("checkpoint: cannot write " + tmp.string());
  }
  fsyncPath(tmp, O_RDONLY);
  fs::rename(tmp, file);
  fsyncPath(dir, O_RDONLY | O_DIRECTORY);
  // Keep this one and the one before it; newer ones are of an abandoned branch (the run resumed
  // from an older one), older ones are no longer needed.
  int kept = 0;
  for (const auto& [index, path] : filesOf(dir, h.rank)) {
    if (index <= h.index && kept < 2) {
      ++kept;
      continue;
    }
    fs::remove(path);
  }
}

std::optional<Checkpoint> readNewestCheckpoint(const fs::path& outDir, int rank,
                                               long long maxIndex) {
  for (const auto& [index, path] : filesOf(checkpointDirectory(outDir), rank)) {
    if (index > maxIndex) continue;
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      Checkpoint c = decode(bytes);
      if (c.header.index != index || c.header.rank != rank)
        throw std::runtime_error("its header names another file");
      c.file = path;
      return c;
    } catch (const std::exception& e) {
      std::cerr << "annulus: checkpoint " << path.string() << " is corrupt or truncated ("
                << e.what() << "); trying the one before\n";
    }
  }
  return std::nullopt;
}

std::optional<CheckpointHeader> newestCheckpointHeader(const fs::path& outDir) {
  if (auto c = readNewestCheckpoint(outDir, 0)) return c->header;
  return std::nullopt;
}

void removeCheckpoints(const fs::path& outDir) {
  std::error_code ec;
  fs::remove_all(checkpointDirectory(outDir), ec);
}

}  // namespace annulus::run
