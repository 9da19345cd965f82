// Result files: atomic writes, curve.csv, particles.csv and the particle-file reader.
#include "ets/io/results.h"

#include <unistd.h>

#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "ets/error.h"

namespace ets {

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  auto failure = [&](const char* what) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    return std::runtime_error("cannot write " + path + ": " + what + ": " + reason);
  };
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw failure("cannot create the temporary file");
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size() &&
                       std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  if (!written) {
    const int saved = errno;
    std::fclose(f);
    errno = saved;
    throw failure("write failed");
  }
  if (std::fclose(f) != 0) throw failure("close failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw failure("rename failed");
}

namespace {

void append(std::string& out, const char* format, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, format, v);
  out += buf;
}

}  // namespace

std::string curve_csv(const std::vector<CurveRow>& rows, bool with_seconds) {
  std::string out =
      "increment,punch_position,solid_fraction,granule_fraction,upper_punch_pressure,"
      "lower_punch_pressure,die_wall_pressure,residual_ratio,solve_residual_ratio,"
      "stagger_change,passes,iterations,evaluations";
  out += with_seconds ? ",seconds\n" : "\n";
  for (const CurveRow& r : rows) {
    out += std::to_string(r.increment);
    for (double v : {r.punch_position, r.solid_fraction, r.granule_fraction,
                     r.upper_punch_pressure, r.lower_punch_pressure, r.die_wall_pressure,
                     r.residual_ratio, r.solve_residual_ratio, r.stagger_change}) {
      out += ',';
      append(out, "%.12g", v);
    }
    out += ',' + std::to_string(r.passes) + ',' + std::to_string(r.iterations) + ',' +
           std::to_string(r.evaluations);
    if (with_seconds) {
      out += ',';
      append(out, "%.12g", r.seconds);
    }
    out += '\n';
  }
  return out;
}

std::string particles_csv(const Bed& bed, const ParticleState& state) {
  assert(state.size() == bed.size());
  std::string out = "id,x,y,z,R0,R,V_cell,P,V_pl,filled\n";
  for (int i = 0; i < bed.size(); ++i) {
    out += std::to_string(i);
    for (double v : {bed.x[i].x(), bed.x[i].y(), bed.x[i].z(), bed.R0[i], state.R[i], state.V[i],
                     state.P[i], state.Vpl[i]}) {
      out += ',';
      append(out, "%.17g", v);
    }
    out += state.filled[i] ? ",1\n" : ",0\n";
  }
  return out;
}

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

std::string at(int line, const std::string& column) {
  return "line " + std::to_string(line) + ", column " + column;
}

}  // namespace

ParticleTable read_particles_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "particle file", path, "cannot be opened for reading");

  std::string line;
  int number = 0;
  bool have_header = false;
  while (!have_header && std::getline(in, line)) {
    ++number;
    have_header = !trim(line).empty();
  }
  if (!have_header)
    throw InputError(path, "line 1", "(empty file)", "a header line naming the columns x,y,z,R0");

  const std::vector<std::string> header = split(line);
  const int header_line = number;
  auto column = [&](const char* name) {
    int found = -1;
    for (std::size_t k = 0; k < header.size(); ++k) {
      if (header[k] != name) continue;
      if (found >= 0)
        throw InputError(path, at(header_line, name), trim(line), "each column named once");
      found = static_cast<int>(k);
    }
    return found;
  };
  const int cx = column("x"), cy = column("y"), cz = column("z"), cR0 = column("R0");
  const std::pair<int, const char*> required[] = {{cx, "x"}, {cy, "y"}, {cz, "z"}, {cR0, "R0"}};
  for (const auto& [index, name] : required)
    if (index < 0)
      throw InputError(path, at(header_line, name), trim(line),
                       "the header must name the columns x, y, z and R0");
  const int cR = column("R"), cV = column("V_cell"), cP = column("P"), cVpl = column("V_pl"),
            cfilled = column("filled");
  const bool with_state = cR >= 0 && cV >= 0 && cP >= 0 && cVpl >= 0 && cfilled >= 0;

  ParticleTable table;
  while (std::getline(in, line)) {
    ++number;
    if (trim(line).empty()) continue;
    const std::vector<std::string> fields = split(line);
    if (fields.size() != header.size())
      throw InputError(path, "line " + std::to_string(number), trim(line),
                       std::to_string(header.size()) + " comma-separated fields as in the header, "
                       "found " + std::to_string(fields.size()));
    auto number_at = [&](int k) {
      const std::string& text = fields[static_cast<std::size_t>(k)];
      const char* begin = text.c_str();
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (text.empty() || *end != '\0' || !std::isfinite(v))
        throw InputError(path, at(number, header[static_cast<std::size_t>(k)]), text,
                         "a finite number");
      return v;
    };
    const double R0 = number_at(cR0);
    if (!(R0 > 0.0))
      throw InputError(path, at(number, "R0"), fields[static_cast<std::size_t>(cR0)],
                       "must be > 0 (m)");
    table.bed.x.emplace_back(number_at(cx), number_at(cy), number_at(cz));
    table.bed.R0.push_back(R0);
    table.line.push_back(number);
    if (with_state) {
      table.state.R.push_back(number_at(cR));
      table.state.V.push_back(number_at(cV));
      table.state.P.push_back(number_at(cP));
      table.state.Vpl.push_back(number_at(cVpl));
      const double filled = number_at(cfilled);
      if (filled != 0.0 && filled != 1.0)
        throw InputError(path, at(number, "filled"), fields[static_cast<std::size_t>(cfilled)],
                         "0 or 1");
      table.state.filled.push_back(filled == 1.0 ? 1 : 0);
    }
  }
  if (table.bed.size() == 0)
    throw InputError(path, "line " + std::to_string(number + 1), "(end of file)",
                     "at least one particle row after the header");
  return table;
}

}  // namespace ets
