#pragma once
// Checkpoint files of a run (docs/checkpoints.md): OUT/checkpoint/ckpt-NNNNNN.rR.bin, one per
// MPI rank R (rank 0 alone in a serial run). A file is
//   magic "ANNULUS-CKPT", format version, engine version, scenario hash, ranks, rank, index,
//   outputs done of outputs, simulated time, payload length, payload, CRC-32 of all before it,
// written to a temporary file, fsynced and renamed over, the directory fsynced; the last two
// indices are kept.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace annulus::run {

struct CheckpointHeader {
  std::string engineVersion;  // annulus version and commit (engineVersionString())
  std::string scenarioHash;
  int ranks = 1, rank = 0;
  long long index = 0;
  long long outputsDone = 0, outputs = 0;
  double time_s = 0.0;
};

struct Checkpoint {
  CheckpointHeader header;
  std::string payload;
  std::filesystem::path file;
};

std::string engineVersionString();
std::filesystem::path checkpointDirectory(const std::filesystem::path& outDir);

// Writes one checkpoint atomically and removes this rank's checkpoints older than the one
// before it. Throws std::runtime_error when the file cannot be written.
void writeCheckpoint(const std::filesystem::path& outDir, const CheckpointHeader& h,
                     const std::string& payload);

// This rank's checkpoints whose index is at most maxIndex, newest first, until one reads back
// whole (magic, lengths, CRC): a corrupt or truncated one is reported on stderr (what, and that
// the one before is tried) and skipped. Nothing when none is valid.
std::optional<Checkpoint> readNewestCheckpoint(const std::filesystem::path& outDir, int rank,
                                               long long maxIndex = (1LL << 62));

// The newest valid checkpoint's header (rank 0), for a caller that reports where a run resumes.
std::optional<CheckpointHeader> newestCheckpointHeader(const std::filesystem::path& outDir);

// Removes OUT/checkpoint/ and everything in it (a cancelled job); no error when absent.
void removeCheckpoints(const std::filesystem::path& outDir);

}  // namespace annulus::run
