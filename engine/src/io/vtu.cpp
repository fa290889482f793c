#include "annulus/io/vtu.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace annulus::io {

namespace {
void put(std::ofstream& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g ", v);
  out << buf;
}
}  // namespace

void writeVtuPoints(const std::string& path, const std::vector<std::array<double, 3>>& points,
                    const std::vector<VtuField>& fields) {
  const std::size_t n = points.size();
  for (const VtuField& f : fields)
    if ((f.components != 1 && f.components != 3) ||
        f.values.size() != n * static_cast<std::size_t>(f.components))
      throw std::runtime_error("vtu field '" + f.name + "' has the wrong size");
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n
      << "\">\n<PointData>\n";
  for (const VtuField& f : fields) {
    out << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\""
        << f.components << "\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < f.values.size(); ++i) {
      put(out, f.values[i]);
      if ((i + 1) % 9 == 0) out << '\n';
    }
    out << "\n</DataArray>\n";
  }
  out << "</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
  for (const auto& p : points) {
    put(out, p[0]);
    put(out, p[1]);
    put(out, p[2]);
    out << '\n';
  }
  out << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out << i << (i % 16 == 15 ? '\n' : ' ');
  out << "\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out << i + 1 << (i % 16 == 15 ? '\n' : ' ');
  out << "\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out << 1 << (i % 32 == 31 ? '\n' : ' ');  // VTK_VERTEX
  out << "\n</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  if (!out) throw std::runtime_error("write failed: " + path);
}

}  // namespace annulus::io
