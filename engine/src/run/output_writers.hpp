#pragma once
// The run's files (rank 0): timeseries.csv row by row (resumable at a checkpoint's length), and
// at the end contact_profile.csv, the SVG plots and the mid strip's circumferential profile.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "annulus/fluid/mps_solver.hpp"
#include "annulus/io/csv.hpp"
#include "annulus/scenario/scenario.hpp"
#include "run/run_state.hpp"

namespace annulus::run {

class TimeseriesWriter {
 public:
  // resumeAt_bytes > 0: the file is cut to that length (the rows up to a checkpoint) and
  // appended to; else it is written afresh with its header.
  TimeseriesWriter(const std::filesystem::path& path, std::uint64_t resumeAt_bytes);
  void row(const Sample& x, long long iterationsInInterval, const structure::EnergyAudit& works);
  std::uint64_t flushedBytes();  // flushes, then the file's length

 private:
  std::filesystem::path path_;
  std::unique_ptr<io::CsvWriter> csv_;
};

// Tangential velocity and pressure around one strip in kStripProfileBins angle bins: the sums,
// 3 x kStripProfileBins (velocity, pressure, count).
inline constexpr int kStripProfileBins = 36;
std::vector<double> stripProfileSums(const fluid::MpsSolver& strip);

struct FinalFiles {
  const Scenario& scenario;
  const structure::StructureSolver& solver;
  const WindowStatistics& window;
  const History& history;
  bool twoWay = false;
  const std::vector<double>* midStripProfile = nullptr;  // two-way: the summed bins
};
void writeFinalFiles(const FinalFiles& f, const std::filesystem::path& dir);

}  // namespace annulus::run
