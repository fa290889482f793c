#include "annulus/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace annulus::io {

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header)
    : out_(path), columns_(header.size()), path_(path) {
  if (!out_) throw std::runtime_error("cannot write " + path);
  for (std::size_t i = 0; i < header.size(); ++i) out_ << (i ? "," : "") << csvField(header[i]);
  out_ << "\n";
}

CsvWriter::CsvWriter(const std::string& path, std::size_t columns, std::ios::openmode mode)
    : out_(path, mode), columns_(columns), path_(path) {
  if (!out_) throw std::runtime_error("cannot append to " + path);
}

CsvWriter CsvWriter::appendTo(const std::string& path, std::size_t columns) {
  return CsvWriter(path, columns, std::ios::out | std::ios::app);
}

void CsvWriter::row(const std::vector<double>& values) {
  if (values.size() != columns_)
    throw std::logic_error("CsvWriter: row width differs from the header");
  char buf[40];
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) out_ << ',';
    if (!std::isfinite(values[i])) {
      out_ << "nan";
      continue;
    }
    const auto r = std::to_chars(buf, buf + sizeof buf, values[i]);
    out_.write(buf, r.ptr - buf);
  }
  out_ << '\n';
  if (!out_) throw std::runtime_error("cannot write " + path_);
}

void CsvWriter::flush() { out_.flush(); }

}  // namespace annulus::io
