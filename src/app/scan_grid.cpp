#include "ets/app/scan_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "ets/error.h"

namespace ets {
namespace {

[[noreturn]] void bad(const std::string& file, const std::string& key, const std::string& value,
                      const std::string& valid) {
  throw InputError(file, key, value, valid);
}

bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(v);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!s.empty() && s.back() == sep) parts.push_back("");
  return parts;
}

}  // namespace

GridAxis parse_grid(const std::string& text, const std::vector<GridAxis>& earlier) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    bad("--grid", text, "(no '=')", "section.key=v1,v2,... or section.key=lo:hi:count[:log]");
  GridAxis axis;
  axis.key = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  const auto dot = axis.key.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == axis.key.size())
    bad("--grid", axis.key, value, "the key must be section.key, e.g. material.hardness");
  const std::string section = axis.key.substr(0, dot);
  if (section == "particles" || section == "container" || section == "output")
    bad("--grid", axis.key, value,
        "the bed, die and output folder are shared by every point; scan keys of [material], "
        "[loading] or [solver]");
  for (const GridAxis& a : earlier)
    if (a.key == axis.key) bad("--grid", axis.key, value, "each key may be scanned once");
  if (value.empty()) bad("--grid", axis.key, "(empty)", "one or more numbers");

  if (value.find(':') != std::string::npos) {
    const std::vector<std::string> f = split(value, ':');
    const bool log = f.size() == 4 && f[3] == "log";
    double lo = 0.0, hi = 0.0, count = 0.0;
    if (!(f.size() == 3 || log) || !parse_number(f[0], lo) || !parse_number(f[1], hi) ||
        !parse_number(f[2], count))
      bad("--grid", axis.key, value, "a range lo:hi:count or lo:hi:count:log of numbers");
    if (!(count >= 1 && count == std::floor(count) && count <= 1e6))
      bad("--grid", axis.key, value, "the count of a range must be an integer in [1, 1e6]");
    if (log && !(lo > 0 && hi > 0)) bad("--grid", axis.key, value, "a log range needs lo, hi > 0");
    const int n = static_cast<int>(count);
    for (int k = 0; k < n; ++k) {
      const double t = n == 1 ? 0.0 : static_cast<double>(k) / (n - 1);
      axis.values.push_back(k == n - 1 && n > 1 ? hi
                            : log                ? lo * std::pow(hi / lo, t)
                                                 : lo + t * (hi - lo));
    }
    return axis;
  }
  for (const std::string& s : split(value, ',')) {
    double v;
    if (!parse_number(s, v))
      bad("--grid", axis.key, s.empty() ? "(empty)" : s, "a finite number (list: v1,v2,...)");
    axis.values.push_back(v);
  }
  return axis;
}

std::vector<ScanPoint> scan_points(const std::vector<GridAxis>& axes, int chain_length) {
  std::vector<ScanPoint> points;
  if (axes.empty()) return points;
  const int n0 = static_cast<int>(axes[0].values.size());
  const int L = chain_length > 0 ? std::min(chain_length, n0) : n0;
  const int per_row = (n0 + L - 1) / L;  // chains along one row of the first axis
  std::size_t total = 1;
  for (const GridAxis& a : axes) total *= a.values.size();
  for (std::size_t index = 0; index < total; ++index) {
    ScanPoint p;
    p.index = static_cast<int>(index);
    std::size_t rest = index;
    for (const GridAxis& a : axes) {
      p.values.push_back(a.values[rest % a.values.size()]);
      rest /= a.values.size();
    }
    const int i0 = static_cast<int>(index % n0), row = static_cast<int>(index / n0);
    p.link = i0 % L;
    p.chain = row * per_row + i0 / L;
    points.push_back(p);
  }
  return points;
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  double i = -1.0, n = 0.0;
  if (slash == std::string::npos || !parse_number(text.substr(0, slash), i) ||
      !parse_number(text.substr(slash + 1), n) || i != std::floor(i) || n != std::floor(n) ||
      !(n >= 1 && i >= 0 && i < n))
    bad("--shard", "--shard", text, "i/n with integers 0 <= i < n");
  return {static_cast<int>(i), static_cast<int>(n)};
}

bool in_shard(const ScanPoint& p, const Shard& s) { return p.chain % s.count == s.index; }

std::string toml_number(double v) {
  char buf[40];
  if (v == std::floor(v) && std::abs(v) < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace ets
