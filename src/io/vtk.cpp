#include "ets/io/vtk.h"

#include <cassert>
#include <cstdio>
#include <vector>

namespace ets {
namespace {

void append_double(std::string& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out += buf;
}

void float64_array(std::string& out, const char* name, const std::vector<double>& values) {
  out += "        <DataArray type=\"Float64\" Name=\"";
  out += name;
  out += "\" format=\"ascii\">\n";
  for (double v : values) {
    out += ' ';
    append_double(out, v);
  }
  out += "\n        </DataArray>\n";
}

}  // namespace

std::string particles_vtu(const Bed& bed, const ParticleState& state) {
  assert(state.size() == bed.size());
  const int n = bed.size();
  const std::string count = std::to_string(n);
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n"
      "  <UnstructuredGrid>\n"
      "    <Piece NumberOfPoints=\"" + count + "\" NumberOfCells=\"" + count + "\">\n"
      "      <PointData Scalars=\"R\">\n";
  float64_array(out, "R", state.R);
  float64_array(out, "R0", bed.R0);
  float64_array(out, "V_cell", state.V);
  float64_array(out, "P", state.P);
  float64_array(out, "V_pl", state.Vpl);
  out += "        <DataArray type=\"Int32\" Name=\"filled\" format=\"ascii\">\n";
  for (char f : state.filled) out += f ? " 1" : " 0";
  out += "\n        </DataArray>\n"
         "      </PointData>\n"
         "      <Points>\n"
         "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& x : bed.x) {
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_double(out, x[k]);
    }
    out += '\n';
  }
  out += "        </DataArray>\n"
         "      </Points>\n"
         "      <Cells>\n"
         "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (int i = 0; i < n; ++i) out += ' ' + std::to_string(i);
  out += "\n        </DataArray>\n"
         "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (int i = 1; i <= n; ++i) out += ' ' + std::to_string(i);
  out += "\n        </DataArray>\n"
         "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (int i = 0; i < n; ++i) out += " 1";  // VTK_VERTEX
  out += "\n        </DataArray>\n"
         "      </Cells>\n"
         "    </Piece>\n"
         "  </UnstructuredGrid>\n"
         "</VTKFile>\n";
  return out;
}

}  // namespace ets
