#pragma once
// Minimal CSV writer (RFC 4180 quoting, shortest round-trip numbers) for time series.
#include <fstream>
#include <string>
#include <vector>

namespace annulus::io {

class CsvWriter {
 public:
  // Opens (truncates) path and writes the header row; throws std::runtime_error on failure.
  CsvWriter(const std::string& path, const std::vector<std::string>& header);
  // Appends rows of `columns` values to an existing file (a run resumed from a checkpoint).
  static CsvWriter appendTo(const std::string& path, std::size_t columns);
  void row(const std::vector<double>& values);  // must have as many values as the header
  void flush();

 private:
  CsvWriter(const std::string& path, std::size_t columns, std::ios::openmode mode);
  std::ofstream out_;
  std::size_t columns_;
  std::string path_;
};

std::string csvField(const std::string& s);  // quoted when it holds a comma, quote or newline

}  // namespace annulus::io
