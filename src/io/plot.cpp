// gnuplot runs on a script in the temporary folder; its stderr is kept for the error message.
#include "ets/io/plot.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace ets {
namespace {

namespace fs = std::filesystem;

/// `s` as a single-quoted shell word.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// `s` as a single-quoted gnuplot string (no escapes; a quote is doubled).
std::string gnuplot_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

bool fail(std::string* error, const std::string& reason) {
  if (error) *error = reason;
  return false;
}

/// The 1-based gnuplot column numbers of `names` in the header of `path`, and whether any data
/// row follows; the reason in `why` when the file cannot be used.
bool find_columns(const std::string& path, const std::vector<std::string>& names,
                  std::vector<int>& columns, std::string& why) {
  std::ifstream in(path);
  std::string header;
  if (!in || !std::getline(in, header)) {
    why = "cannot read " + path;
    return false;
  }
  if (!header.empty() && header.back() == '\r') header.pop_back();
  std::vector<std::string> fields;
  std::stringstream ss(header);
  for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
  for (const std::string& name : names) {
    int found = 0;
    for (std::size_t k = 0; k < fields.size(); ++k)
      if (fields[k] == name) found = static_cast<int>(k) + 1;
    if (!found) {
      why = path + " has no column " + name;
      return false;
    }
    columns.push_back(found);
  }
  std::string row;
  while (std::getline(in, row))
    if (row.find_first_not_of(" \t\r") != std::string::npos) return true;
  why = path + " has no data rows";
  return false;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// Runs gnuplot on `body` (everything after the terminal and output lines) for a png of
// `size` ("W,H"), written to a temporary file beside `png_path` and renamed into place.
bool run_gnuplot(const std::string& body, const std::string& size, const std::string& png_path,
                 std::string* error) {
  static std::atomic<int> calls{0};
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(calls++);
  std::error_code ec;
  const fs::path tmpdir = fs::temp_directory_path(ec);
  if (ec) return fail(error, "no temporary folder: " + ec.message());
  const fs::path script = tmpdir / ("ets_plot_" + tag + ".gp");
  const fs::path log = tmpdir / ("ets_plot_" + tag + ".log");
  const std::string tmp_png = png_path + ".tmp." + tag;
  {
    std::ofstream gp(script);
    gp << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
          "  set terminal pngcairo size " << size << " enhanced font ',10'\n"
          "} else {\n"
          "  set terminal png size " << size << "\n"
          "}\n"
       << "set output " << gnuplot_quote(tmp_png) << "\n"
       << body << "unset output\n";
    if (!gp) return fail(error, "cannot write the gnuplot script " + script.string());
  }

  const std::string command = "gnuplot " + shell_quote(script.string()) + " >" +
                              shell_quote(log.string()) + " 2>&1";
  const int status = std::system(command.c_str());
  const std::string output = read_text(log);
  fs::remove(script, ec);
  fs::remove(log, ec);

  std::string reason;
  if (status == -1)
    reason = "cannot start a shell to run gnuplot";
  else if (!WIFEXITED(status))
    reason = "gnuplot was killed";
  else if (WEXITSTATUS(status) == 127)
    reason = "gnuplot is not installed (not found on PATH)";
  else if (WEXITSTATUS(status) != 0)
    reason = "gnuplot failed (exit " + std::to_string(WEXITSTATUS(status)) + "): " + output;
  else if (!fs::exists(tmp_png, ec) || fs::file_size(tmp_png, ec) == 0)
    reason = "gnuplot wrote no image: " + output;
  if (!reason.empty()) {
    fs::remove(tmp_png, ec);
    return fail(error, reason);
  }
  fs::rename(tmp_png, png_path, ec);
  if (ec) {
    fs::remove(tmp_png, ec);
    return fail(error, "cannot rename the plot to " + png_path + ": " + ec.message());
  }
  return true;
}

}  // namespace

bool plot_curve(const std::string& curve_csv_path, const std::string& png_path,
                std::string* error) {
  try {
    std::vector<int> col;
    std::string why;
    if (!find_columns(curve_csv_path, {"solid_fraction", "upper_punch_pressure",
                                       "die_wall_pressure"},
                      col, why))
      return fail(error, why);
    const std::string D = "column(" + std::to_string(col[0]) + ")";
    const std::string up = "(column(" + std::to_string(col[1]) + ")/1e6)";
    const std::string wall = "(column(" + std::to_string(col[2]) + ")/1e6)";
    const std::string data = gnuplot_quote(curve_csv_path);
    std::ostringstream gp;
    gp << "set datafile separator ','\n"
          "set grid\n"
          "set key top left\n"
          "set multiplot layout 1,2\n"
          "set xlabel 'solid fraction D'\n"
          "set ylabel 'pressure (MPa)'\n"
          "set title 'Pressures'\n"
       << "plot " << data << " skip 1 using (" << D << "):" << up
       << " with linespoints pt 7 ps 0.5 title 'upper punch', \\\n     " << data
       << " skip 1 using (" << D << "):" << wall
       << " with linespoints pt 7 ps 0.5 title 'die wall'\n"
       << "set xlabel 'upper punch pressure (MPa)'\n"
          "set ylabel 'ln(1/(1-D))'\n"
          "set title 'Heckel'\n"
          "unset key\n"
       << "plot " << data << " skip 1 using " << up << ":(log(1/(1-" << D
       << "))) with linespoints pt 7 ps 0.5\n"
       << "unset multiplot\n";
    return run_gnuplot(gp.str(), "1200,500", png_path, error);
  } catch (const std::exception& e) {
    return fail(error, std::string("plot failed: ") + e.what());
  }
}

bool plot_work_precision(const std::string& csv_path, const std::vector<std::string>& methods,
                         const std::string& png_path, std::string* error) {
  try {
    std::vector<int> col;
    std::string why;
    if (!find_columns(csv_path, {"method", "stagger", "seconds", "error"}, col, why))
      return fail(error, why);
    const std::string method = "strcol(" + std::to_string(col[0]) + ")";
    const std::string stagger = "strcol(" + std::to_string(col[1]) + ")";
    const std::string seconds = "column(" + std::to_string(col[2]) + ")";
    const std::string err = "column(" + std::to_string(col[3]) + ")";
    const std::string data = gnuplot_quote(csv_path);
    std::ostringstream gp;
    gp << "set datafile separator ','\n"
          "set logscale xy\n"
          "set format x '10^{%L}'\n"
          "set grid\n"
          "set key outside right\n"
          "set xlabel 'error in the upper punch pressure (largest relative deviation)'\n"
          "set ylabel 'wall time (s)'\n"
          "set title 'Work against precision'\n"
          "plot ";
    int series = 0;
    for (const std::string& m : methods)
      for (const char* s : {"converged", "lagged"}) {
        gp << (series ? ", \\\n     " : "") << data << " skip 1 using ((" << method << " eq "
           << gnuplot_quote(m) << " && " << stagger << " eq '" << s << "' && " << err
           << " > 0) ? " << err << " : NaN):(" << seconds << ") with points pt "
           << (std::string(s) == "converged" ? 7 : 6) << " lc " << 1 + series / 2
           << " ps 1.2 title " << gnuplot_quote(m + ", " + s);
        ++series;
      }
    gp << "\n";
    return run_gnuplot(gp.str(), "1000,650", png_path, error);
  } catch (const std::exception& e) {
    return fail(error, std::string("plot failed: ") + e.what());
  }
}

namespace {

/// The values of column `col` (1-based) of a csv, for the choice of log scale.
std::vector<double> column_values(const std::string& path, int col) {
  std::ifstream in(path);
  std::string row;
  std::getline(in, row);
  std::vector<double> values;
  while (std::getline(in, row)) {
    std::stringstream ss(row);
    std::string f;
    for (int k = 1; std::getline(ss, f, ','); ++k)
      if (k == col && !f.empty()) values.push_back(std::strtod(f.c_str(), nullptr));
  }
  return values;
}

bool wants_log(const std::vector<double>& v) {
  if (v.empty()) return false;
  double lo = v[0], hi = v[0];
  for (double x : v) lo = std::min(lo, x), hi = std::max(hi, x);
  return lo > 0.0 && hi >= 10.0 * lo;
}

}  // namespace

bool plot_scan(const std::string& csv_path, const std::string& x_key, const std::string& y_key,
               const std::string& value, const std::string& png_path, std::string* error) {
  try {
    std::vector<std::string> names = {x_key, value};
    if (!y_key.empty()) names.push_back(y_key);
    std::vector<int> col;
    std::string why;
    if (!find_columns(csv_path, names, col, why)) return fail(error, why);
    const std::string x = "column(" + std::to_string(col[0]) + ")";
    const std::string v = "(column(" + std::to_string(col[1]) + ")/1e6)";
    const std::string data = gnuplot_quote(csv_path);
    std::ostringstream gp;
    gp << "set datafile separator ','\n"
          "set datafile missing ''\n"
          "set grid\n"
       << "set termoption noenhanced\n"  // keys hold underscores
       << "set title " << gnuplot_quote("scan: " + value) << "\n"
       << "set xlabel " << gnuplot_quote(x_key) << "\n";
    if (wants_log(column_values(csv_path, col[0]))) gp << "set logscale x\n";
    if (y_key.empty()) {
      gp << "set ylabel " << gnuplot_quote(value + " (MPa)") << "\n"
         << "unset key\n"
         << "plot " << data << " skip 1 using (" << x << "):" << v << " with linespoints pt 7\n";
    } else {
      const std::string y = "column(" + std::to_string(col[2]) + ")";
      if (wants_log(column_values(csv_path, col[2]))) gp << "set logscale y\n";
      gp << "set ylabel " << gnuplot_quote(y_key) << "\n"
         << "set cblabel " << gnuplot_quote(value + " (MPa)") << "\n"
         << "set palette rgbformulae 33,13,10\n"
         << "unset key\n"
         << "set offsets graph 0.08, graph 0.08, graph 0.08, graph 0.08\n"
         << "plot " << data << " skip 1 using (" << x << "):(" << y << "):" << v
         << " with points pt 5 ps 5 lc palette\n";
    }
    return run_gnuplot(gp.str(), "900,650", png_path, error);
  } catch (const std::exception& e) {
    return fail(error, std::string("plot failed: ") + e.what());
  }
}

bool plot_fit(const std::string& data_csv, const std::string& curve_csv_path,
              const std::string& png_path, std::string* error) {
  try {
    std::vector<int> dcol, ccol;
    std::string why;
    if (!find_columns(data_csv, {"solid_fraction", "pressure"}, dcol, why)) return fail(error, why);
    if (!find_columns(curve_csv_path, {"solid_fraction", "upper_punch_pressure"}, ccol, why))
      return fail(error, why);
    std::ostringstream gp;
    gp << "set datafile separator ','\n"
          "set grid\n"
          "set key top left\n"
          "set xlabel 'solid fraction D'\n"
          "set ylabel 'upper punch pressure (MPa)'\n"
          "set title 'Fit'\n"
       << "plot " << gnuplot_quote(data_csv) << " skip 1 using " << dcol[0] << ":(column("
       << dcol[1] << ")/1e6) with points pt 7 title 'measured', \\\n     "
       << gnuplot_quote(curve_csv_path) << " skip 1 using " << ccol[0] << ":(column(" << ccol[1]
       << ")/1e6) with lines lw 2 title 'fitted'\n";
    return run_gnuplot(gp.str(), "900,600", png_path, error);
  } catch (const std::exception& e) {
    return fail(error, std::string("plot failed: ") + e.what());
  }
}

}  // namespace ets
