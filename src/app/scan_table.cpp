#include "ets/app/scan_table.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "ets/app/curve_measures.h"
#include "ets/io/json.h"

#include "ets/number_text.h"

namespace ets {
namespace {


std::string opt(const std::optional<double>& v) { return v ? format_g(*v, kTableDigits) : std::string(); }

/// A CSV field: quoted when it holds a comma, quote or line break.
std::string field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' || c == '\r' ? ' ' : c);
  return out + "\"";
}

void by_point(std::vector<ScanRow>& rows) {
  std::sort(rows.begin(), rows.end(), [](const ScanRow& a, const ScanRow& b) { return a.point < b.point; });
}

}  // namespace

void measure_curve(const std::vector<CurveRow>& rows, ScanRow& row) {
  row.pressure.clear();
  for (double D : kScanSolidFractions) row.pressure.push_back(pressure_at(rows, D));
  if (const auto h = heckel_fit(rows)) row.heckel_yield_pressure = h->yield_pressure;
  if (!rows.empty()) row.final = rows.back();
  row.iterations = 0;
  for (const CurveRow& r : rows) row.iterations += r.iterations;
}

std::string scan_csv(const std::vector<GridAxis>& axes, std::vector<ScanRow> rows) {
  by_point(rows);
  std::string out = "point";
  for (const GridAxis& a : axes) out += "," + a.key;
  out += ",status";
  for (double D : kScanSolidFractions) {
    char name[32];
    std::snprintf(name, sizeof name, ",P_upper_%.2f", D);
    out += name;
  }
  out += ",heckel_yield_pressure,final_solid_fraction,final_upper_punch_pressure,"
         "final_die_wall_pressure,final_residual_ratio,increments,iterations,evaluations,warm_starts,message\n";
  for (const ScanRow& r : rows) {
    out += std::to_string(r.point);
    for (double v : r.values) out += "," + format_g(v, kTableDigits);
    out += "," + r.status;
    for (std::size_t k = 0; k < std::size(kScanSolidFractions); ++k)
      out += "," + (k < r.pressure.size() ? opt(r.pressure[k]) : std::string());
    out += "," + opt(r.heckel_yield_pressure);
    if (r.final)
      out += "," + format_g(r.final->solid_fraction, kTableDigits) + "," + format_g(r.final->upper_punch_pressure, kTableDigits) + "," +
             format_g(r.final->die_wall_pressure, kTableDigits) + "," + format_g(r.final->residual_ratio, kTableDigits);
    else
      out += ",,,,";
    out += "," + std::to_string(r.increments) + "," + std::to_string(r.iterations) + "," +
           std::to_string(r.evaluations) + "," +
           std::to_string(r.warm_starts) + "," + field(r.message) + "\n";
  }
  return out;
}

std::string scan_costs_csv(std::vector<ScanRow> rows) {
  by_point(rows);
  std::string out = "point,seconds\n";
  for (const ScanRow& r : rows) out += std::to_string(r.point) + "," + format_g(r.seconds, kTableDigits) + "\n";
  return out;
}

std::string scan_plot_column(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  // Plain split: the P_upper columns come before the quoted message, the only quoted field.
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    return f;
  };
  const std::vector<std::string> header = split(line);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) rows.push_back(split(line));
  std::string chosen;
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c].rfind("P_upper_", 0) != 0) continue;
    bool any = false;
    for (const auto& r : rows) any = any || (c < r.size() && !r[c].empty());
    if (!any) continue;
    chosen = header[c];
    if (chosen == kScanPlotColumn) break;
  }
  return chosen.empty() ? std::string(kScanPlotColumn) : chosen;
}

std::string scan_manifest(const std::string& case_path, const std::vector<std::string>& sets,
                          const std::vector<GridAxis>& axes, int points, int chains,
                          int chain_length, const Shard& shard) {
  JsonWriter w;
  w.begin_object().key("case").value(case_path).key("sets").begin_array();
  for (const std::string& s : sets) w.value(s);
  w.end_array().key("axes").begin_array();
  for (const GridAxis& a : axes) {
    w.begin_object().key("key").value(a.key).key("values").begin_array();
    for (double v : a.values) w.value(v);
    w.end_array().end_object();
  }
  w.end_array().key("points").value(points).key("chains").value(chains).key("chain_length").value(chain_length);
  w.key("shard").value(std::to_string(shard.index) + "/" + std::to_string(shard.count));
  return w.end_object().str();
}

}  // namespace ets
