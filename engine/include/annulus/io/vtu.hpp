#pragma once
// VTK XML UnstructuredGrid (.vtu) of points with point data, one vertex cell per point:
// readable by ParaView. ASCII, fixed formatting, so the same data give the same bytes.
#include <array>
#include <string>
#include <vector>

namespace annulus::io {

struct VtuField {
  std::string name;
  int components = 1;          // 1 (scalar) or 3 (vector)
  std::vector<double> values;  // points * components
};

// Throws std::runtime_error when the file cannot be written or a field has the wrong size.
void writeVtuPoints(const std::string& path, const std::vector<std::array<double, 3>>& points,
                    const std::vector<VtuField>& fields);

}  // namespace annulus::io
