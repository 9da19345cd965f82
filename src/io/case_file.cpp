// The case reader: TOML text → validated CaseSpec. The only file that includes toml++.
//
// Order of work: parse the text; reject unknown sections; apply --set overrides (each names a
// known key); reject unknown keys; read and check every key in schema order. A key that came
// from --set is reported with file "--set". The effective table is serialised by our own writer
// (sections and keys in schema order, floats in the shortest form that reads back exactly),
// which is also how final_case_text writes final.toml.
#include "ets/io/case_file.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "ets/error.h"

namespace ets {

const char* to_string(Method m) {
  switch (m) {
    case Method::Fire: return "fire";
    case Method::Lbfgs: return "lbfgs";
    case Method::Newton: return "newton";
    case Method::Auto: return "auto";
  }
  return "?";
}

const char* to_string(Stagger s) {
  switch (s) {
    case Stagger::Converged: return "converged";
    case Stagger::Lagged: return "lagged";
  }
  return "?";
}

const char* to_string(Control c) { return c == Control::Force ? "force" : "displacement"; }

namespace {

namespace fs = std::filesystem;

const char* const kSetFile = "--set";

struct Section {
  const char* name;
  std::vector<const char*> keys;
};

const std::vector<Section>& schema() {
  static const std::vector<Section> sections = {
      {"container", {"shape", "radius", "size", "z_top"}},
      {"particles",
       {"count", "diameter_min", "diameter_max", "seed", "fill_height", "settle_iterations", "level",
        "file"}},
      {"material", {"hardness", "bulk_modulus", "alpha", "beta", "porosity", "densification"}},
      {"loading", {"control", "target_solid_fraction", "target_pressure", "increments", "strain_ratio",
                   "adaptive", "min_step", "max_step"}},
      {"solver",
       {"method", "tolerance", "stagger", "stagger_tol", "max_passes", "max_iterations", "max_seconds",
        "neighbor_skin", "cap_fast_path", "reuse_factorization", "linearised_volumes", "local_cells",
        "cell_topology", "reuse_preconditioner", "preconditioner",
        "consistent_newton", "consistent_relaxation", "pass_forcing"}},
      {"output", {"dir", "vtk_every"}},
  };
  return sections;
}

const Section* find_section(const std::string& name) {
  for (const Section& s : schema())
    if (name == s.name) return &s;
  return nullptr;
}

bool has_key(const Section& s, const std::string& key) {
  return std::any_of(s.keys.begin(), s.keys.end(), [&](const char* k) { return key == k; });
}

template <class List>
std::string join(const List& items, const char* quote = "") {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += ", ";
    out += quote;
    out += item;
    out += quote;
  }
  return out;
}

std::string section_names() {
  std::vector<const char*> names;
  for (const Section& s : schema()) names.push_back(s.name);
  return join(names);
}

// ---- TOML text of values (messages, CaseSpec::text, final.toml) ----------------------------

/// The fewest significant digits that read back exactly, as a TOML float: fixed notation for
/// exponents in [-4, 6) (50.0, 0.005), else the exponent form without padding (5e7, 1.5e-9).
std::string toml_float(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  const auto e = s.find('e');
  if (e != std::string::npos) {
    const int exponent = std::atoi(s.c_str() + e + 1);
    if (exponent >= -4 && exponent < 6) {
      std::snprintf(buf, sizeof buf, "%.*g", exponent + 1, v);
      s = buf;
    } else {
      const std::string digits = std::to_string(std::abs(exponent));
      s = s.substr(0, e) + (exponent < 0 ? "e-" : "e") + digits;
    }
  }
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\f': out += "\\f"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

/// A node as TOML text; tables (which never are valid values of a key) as "{...}".
std::string toml_text(const toml::node& node) {
  if (auto v = node.as_string()) return toml_string(v->get());
  if (auto v = node.as_integer()) return std::to_string(v->get());
  if (auto v = node.as_floating_point()) return toml_float(v->get());
  if (auto v = node.as_boolean()) return v->get() ? "true" : "false";
  if (auto a = node.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + toml_text(*a->get(i));
    return out + "]";
  }
  if (node.is_table()) return "{...}";
  std::ostringstream os;  // dates and times
  node.visit([&](const auto& v) { os << v; });
  return os.str();
}

/// Root tables in schema order, keys in schema order (after validation nothing else is left).
std::string serialise(const toml::table& root) {
  std::string out;
  for (const Section& s : schema()) {
    const toml::table* t = root.get_as<toml::table>(s.name);
    if (!t) continue;
    if (!out.empty()) out += "\n";
    out += "[" + std::string(s.name) + "]\n";
    for (const char* key : s.keys)
      if (const toml::node* n = t->get(key)) out += std::string(key) + " = " + toml_text(*n) + "\n";
  }
  return out;
}

// ---- ranges ----------------------------------------------------------------------------------

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string text() const {
    if (std::isinf(hi)) return (lo_open ? "> " : ">= ") + number_text(lo);
    return std::string("in ") + (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) +
           (hi_open ? ")" : "]");
  }
};

Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
Range any_real() { return {}; }

constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();

// ---- the reader ------------------------------------------------------------------------------

class Reader {
 public:
  Reader(const toml::table& root, std::string path, std::set<std::string> overridden)
      : root_(root), path_(std::move(path)), overridden_(std::move(overridden)) {}

  const std::string& path() const { return path_; }
  bool overridden(const std::string& key) const { return overridden_.count(key) > 0; }

  [[noreturn]] void fail(const std::string& key, const std::string& value,
                         const std::string& valid) const {
    throw InputError(overridden_.count(key) ? kSetFile : path_, key, value, valid);
  }

  const toml::node* find(const char* section, const char* key) const {
    const toml::table* t = root_.get_as<toml::table>(section);
    return t ? t->get(key) : nullptr;
  }
  bool has(const char* section, const char* key) const { return find(section, key) != nullptr; }
  std::string written(const char* section, const char* key) const {
    const toml::node* n = find(section, key);
    return n ? toml_text(*n) : "(missing)";
  }

  /// A float (integers accepted), finite and in `range`; nullopt when absent.
  std::optional<double> real(const char* section, const char* key, const Range& range,
                             const char* unit) const {
    const toml::node* n = find(section, key);
    if (!n) return std::nullopt;
    const std::string name = full(section, key);
    double v;
    if (auto f = n->as_floating_point()) {
      v = f->get();
    } else if (auto i = n->as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      fail(name, toml_text(*n), "expected a float (an integer is accepted)" + range_part(range) +
                                    unit_part(unit));
    }
    if (!std::isfinite(v) || !range.contains(v))
      fail(name, toml_text(*n), "must be finite" + range_part(range) + unit_part(unit));
    return v;
  }
  double real(const char* section, const char* key, const Range& range, const char* unit,
              double fallback) const {
    return real(section, key, range, unit).value_or(fallback);
  }
  double required_real(const char* section, const char* key, const Range& range,
                       const char* unit) const {
    if (auto v = real(section, key, range, unit)) return *v;
    fail(full(section, key), "(missing)",
         "required: a float" + range_part(range) + unit_part(unit));
  }

  /// An integer in [lo, hi]; nullopt when absent. Floats are rejected.
  std::optional<std::int64_t> integer(const char* section, const char* key, std::int64_t lo,
                                      std::int64_t hi) const {
    const toml::node* n = find(section, key);
    if (!n) return std::nullopt;
    auto i = n->as_integer();
    if (!i) fail(full(section, key), toml_text(*n), "expected an integer " + int_range(lo, hi));
    if (i->get() < lo || i->get() > hi)
      fail(full(section, key), toml_text(*n), "must be an integer " + int_range(lo, hi));
    return i->get();
  }
  int int_value(const char* section, const char* key, std::int64_t lo, std::int64_t hi,
                int fallback) const {
    return static_cast<int>(integer(section, key, lo, hi).value_or(fallback));
  }

  std::optional<std::string> string(const char* section, const char* key) const {
    const toml::node* n = find(section, key);
    if (!n) return std::nullopt;
    auto s = n->as_string();
    if (!s) fail(full(section, key), toml_text(*n), "expected a string");
    return s->get();
  }

  std::optional<bool> boolean(const char* section, const char* key) const {
    const toml::node* n = find(section, key);
    if (!n) return std::nullopt;
    auto b = n->as_boolean();
    if (!b) fail(full(section, key), toml_text(*n), "expected a boolean (true or false)");
    return b->get();
  }

  /// One of `words`; nullopt when absent.
  std::optional<std::size_t> word(const char* section, const char* key,
                                  const std::vector<const char*>& words) const {
    const toml::node* n = find(section, key);
    if (!n) return std::nullopt;
    const std::string valid = "one of " + join(words, "\"");
    auto s = n->as_string();
    if (!s) fail(full(section, key), toml_text(*n), "expected a string, " + valid);
    for (std::size_t i = 0; i < words.size(); ++i)
      if (s->get() == words[i]) return i;
    fail(full(section, key), toml_text(*n), valid);
  }

  /// An array of three numbers (integers accepted), each finite and in `range`.
  std::optional<Vec3> vec3(const char* section, const char* key, const Range& range,
                           const char* unit) const {
    const toml::node* n = find(section, key);
    if (!n) return std::nullopt;
    const std::string valid =
        "expected an array of 3 finite numbers, each" + range_part(range) + unit_part(unit);
    auto a = n->as_array();
    if (!a || a->size() != 3) fail(full(section, key), toml_text(*n), valid);
    Vec3 v;
    for (int k = 0; k < 3; ++k) {
      const toml::node& e = *a->get(static_cast<std::size_t>(k));
      if (auto f = e.as_floating_point()) {
        v[k] = f->get();
      } else if (auto i = e.as_integer()) {
        v[k] = static_cast<double>(i->get());
      } else {
        fail(full(section, key), toml_text(*n), valid);
      }
      if (!std::isfinite(v[k]) || !range.contains(v[k]))
        fail(full(section, key), toml_text(*n), valid);
    }
    return v;
  }

  static std::string full(const char* section, const char* key) {
    return std::string(section) + "." + key;
  }

 private:
  static std::string range_part(const Range& r) {
    return std::isinf(r.lo) && std::isinf(r.hi) ? "" : ", " + r.text();
  }
  static std::string unit_part(const char* unit) {
    return *unit ? std::string(" (") + unit + ")" : "";
  }
  static std::string int_range(std::int64_t lo, std::int64_t hi) {
    if (hi == std::numeric_limits<std::int64_t>::max() || hi == kIntMax)
      return ">= " + std::to_string(lo);
    return "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }

  const toml::table& root_;
  std::string path_;
  std::set<std::string> overridden_;
};

ContainerSpec read_container(const Reader& r) {
  ContainerSpec c;
  const auto shape = r.word("container", "shape", {"cylinder", "box"});
  if (!shape) r.fail("container.shape", "(missing)", "required: one of \"cylinder\", \"box\"");
  c.shape = *shape == 0 ? ContainerShape::Cylinder : ContainerShape::Box;
  if (c.shape == ContainerShape::Cylinder) {
    if (r.has("container", "size"))
      r.fail("container.size", r.written("container", "size"),
             "only for container.shape = \"box\" (this case is a \"cylinder\": use radius)");
    if (r.has("loading", "strain_ratio"))
      r.fail("loading.strain_ratio", r.written("loading", "strain_ratio"),
             "only for container.shape = \"box\" (this case is a \"cylinder\")");
    c.radius = r.required_real("container", "radius", positive(), "m");
    c.z_top = r.real("container", "z_top", non_negative(), "m", 0.0);
  } else {
    for (const char* key : {"radius", "z_top"})
      if (r.has("container", key))
        r.fail(Reader::full("container", key), r.written("container", key),
               "only for container.shape = \"cylinder\" (this case is a \"box\": use size)");
    const auto size = r.vec3("container", "size", positive(), "m");
    if (!size)
      r.fail("container.size", "(missing)",
             "required for a box: an array of 3 finite numbers, each > 0 (m)");
    c.size = *size;
  }
  return c;
}

ParticlesSpec read_particles(const Reader& r) {
  ParticlesSpec p;
  if (auto file = r.string("particles", "file")) {
    for (const char* key : {"count", "diameter_min", "diameter_max", "settle_iterations", "level"})
      if (r.has("particles", key))
        r.fail(Reader::full("particles", key), r.written("particles", key),
               "not with particles.file = " + toml_string(*file) +
                   ": give either a particle file or a fill (count, diameter_min, diameter_max, "
                   "settle_iterations, level)");
    if (file->empty()) r.fail("particles.file", "\"\"", "a path to a particle CSV file");
    const fs::path folder = fs::path(r.path()).parent_path();
    fs::path resolved = fs::path(*file);
    if (resolved.is_relative()) resolved = folder / resolved;
    p.file = fs::absolute(resolved).lexically_normal().string();
  } else {
    const auto count = r.integer("particles", "count", 1, kIntMax);
    if (!count)
      r.fail("particles.count", "(missing)",
             "required (unless particles.file is given): an integer >= 1");
    p.count = static_cast<int>(*count);
    p.diameter_min = r.required_real("particles", "diameter_min", positive(), "m");
    p.diameter_max = r.required_real("particles", "diameter_max", positive(), "m");
    if (p.diameter_max < p.diameter_min)
      r.fail("particles.diameter_max", r.written("particles", "diameter_max"),
             "must be >= particles.diameter_min = " + r.written("particles", "diameter_min"));
  }
  p.seed = static_cast<std::uint64_t>(r.integer("particles", "seed", 0,
                                                std::numeric_limits<std::int64_t>::max())
                                          .value_or(static_cast<std::int64_t>(p.seed)));
  p.fill_height = r.real("particles", "fill_height", non_negative(), "m", p.fill_height);
  p.settle_iterations = r.int_value("particles", "settle_iterations", 1, kIntMax, p.settle_iterations);
  p.level = r.boolean("particles", "level").value_or(p.level);
  return p;
}

Material read_material(const Reader& r) {
  Material m;
  m.hardness = r.required_real("material", "hardness", any_real(), "Pa");
  m.bulk_modulus = r.required_real("material", "bulk_modulus", any_real(), "Pa");
  m.alpha = r.real("material", "alpha", any_real(), "", m.alpha);
  m.beta = r.real("material", "beta", any_real(), "", m.beta);
  m.porosity = r.real("material", "porosity", any_real(), "", m.porosity);
  m.densification = r.boolean("material", "densification").value_or(m.densification);
  try {
    m.validate(r.path());
  } catch (const InputError& e) {
    // A violated constraint whose key came from --set is reported as the override's fault.
    if (r.overridden(e.key())) throw InputError(kSetFile, e.key(), e.value(), e.valid());
    throw;
  }
  return m;
}

// loading.adaptive with its step bounds, in D (displacement) or Pa (force).
void read_adaptive(const Reader& r, LoadingSpec& l) {
  l.adaptive = r.boolean("loading", "adaptive").value_or(false);
  const bool force = l.control == Control::Force;
  const char* unit = force ? "Pa" : "";
  if (!l.adaptive) {
    for (const char* key : {"min_step", "max_step"})
      if (r.has("loading", key))
        r.fail(std::string("loading.") + key, r.written("loading", key), "only with loading.adaptive = true");
    return;
  }
  const Range range = force ? Range{0.0, 1e12, true, false} : Range{0.0, 1.0, true, true};
  l.min_step = r.required_real("loading", "min_step", range, unit);
  l.max_step = r.required_real("loading", "max_step", range, unit);
  if (l.max_step < l.min_step)
    r.fail("loading.max_step", r.written("loading", "max_step"), ">= loading.min_step");
}

LoadingSpec read_loading(const Reader& r, ContainerShape shape) {
  LoadingSpec l;
  if (auto c = r.word("loading", "control", {"displacement", "force"}))
    l.control = *c == 0 ? Control::Displacement : Control::Force;
  if (l.control == Control::Force) {
    // The punch is a degree of freedom: the pressure sets the load, the solid fraction follows.
    for (const char* key : {"target_solid_fraction", "strain_ratio"})
      if (r.has("loading", key))
        r.fail(std::string("loading.") + key, r.written("loading", key),
               "only with loading.control = \"displacement\" (force control ramps target_pressure)");
    l.target_pressure = r.required_real("loading", "target_pressure", Range{0.0, 1e12, true, false}, "Pa");
    l.increments = r.int_value("loading", "increments", 1, 1000000, l.increments);
    read_adaptive(r, l);
    return l;
  }
  if (r.has("loading", "target_pressure"))
    r.fail("loading.target_pressure", r.written("loading", "target_pressure"),
           "only with loading.control = \"force\"");
  l.target_solid_fraction =
      r.required_real("loading", "target_solid_fraction", Range{0.0, 1.0, true, true}, "");
  l.increments = r.int_value("loading", "increments", 1, 1000000, l.increments);
  if (shape == ContainerShape::Box) {
    if (auto ratio = r.vec3("loading", "strain_ratio", non_negative(), "")) {
      if (ratio->isZero(0.0))
        r.fail("loading.strain_ratio", r.written("loading", "strain_ratio"),
               "components >= 0, not all 0");
      l.strain_ratio = *ratio;
    }
  }
  read_adaptive(r, l);
  return l;
}

SolverSpec read_solver(const Reader& r) {
  SolverSpec s;
  if (auto m = r.word("solver", "method", {"fire", "lbfgs", "newton", "auto"}))
    s.method = std::array{Method::Fire, Method::Lbfgs, Method::Newton, Method::Auto}[*m];
  s.tolerance = r.real("solver", "tolerance", Range{0.0, 0.1, true, false}, "", s.tolerance);
  if (auto m = r.word("solver", "stagger", {"converged", "lagged"}))
    s.stagger = *m == 0 ? Stagger::Converged : Stagger::Lagged;
  s.stagger_tol = r.real("solver", "stagger_tol", Range{0.0, 1.0, true, true}, "", s.stagger_tol);
  s.max_passes = r.int_value("solver", "max_passes", 1, kIntMax, s.max_passes);
  s.max_seconds = r.real("solver", "max_seconds", Range{0.0, 1e9}, "s", s.max_seconds);
  s.max_iterations = r.int_value("solver", "max_iterations", 1, kIntMax, s.max_iterations);
  s.neighbor_skin = r.real("solver", "neighbor_skin", Range{0.0, 1.0}, "", s.neighbor_skin);
  s.cap_fast_path = r.boolean("solver", "cap_fast_path").value_or(s.cap_fast_path);
  s.reuse_factorization = r.boolean("solver", "reuse_factorization").value_or(s.reuse_factorization);
  s.linearised_volumes = r.boolean("solver", "linearised_volumes").value_or(s.linearised_volumes);
  s.local_cells = r.boolean("solver", "local_cells").value_or(s.local_cells);
  s.cell_topology = r.boolean("solver", "cell_topology").value_or(s.cell_topology);
  s.reuse_preconditioner =
      r.boolean("solver", "reuse_preconditioner").value_or(s.reuse_preconditioner);
  if (auto m = r.word("solver", "preconditioner", {"exact", "bounded"}))
    s.preconditioner = *m == 0 ? FeedbackCoupling::exact : FeedbackCoupling::bounded;
  s.consistent_newton = r.real("solver", "consistent_newton", Range{0.0, 1.0, false, true}, "",
                               s.consistent_newton);
  s.consistent_relaxation =
      r.int_value("solver", "consistent_relaxation", 0, kIntMax, s.consistent_relaxation);
  s.pass_forcing = r.real("solver", "pass_forcing", Range{0.0, 1.0, false, true}, "", s.pass_forcing);
  return s;
}

OutputSpec read_output(const Reader& r) {
  OutputSpec o;
  if (auto dir = r.string("output", "dir")) {
    if (dir->empty()) r.fail("output.dir", "\"\"", "a non-empty directory path");
    o.dir = *dir;
  } else {
    std::string stem = fs::path(r.path()).stem().string();
    o.dir = "results/" + (stem.empty() ? std::string("case") : stem);
  }
  o.vtk_every = r.int_value("output", "vtk_every", 0, kIntMax, o.vtk_every);
  return o;
}

/// The source line `line` (1-based) of `text`, trimmed.
std::string source_line(const std::string& text, std::size_t line) {
  std::istringstream in(text);
  std::string s;
  std::size_t i = 0;
  while (i < line && std::getline(in, s)) ++i;
  if (i < line) return "";
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

/// Applies one "section.key=value" override to `root`; returns "section.key".
std::string apply_override(toml::table& root, const std::string& o) {
  const auto eq = o.find('=');
  if (eq == std::string::npos)
    throw InputError(kSetFile, o, "(no '=')", "expected section.key=value");
  const std::string name = trim(o.substr(0, eq));
  const std::string value = o.substr(eq + 1);
  const auto dot = name.find('.');
  const Section* s = dot == std::string::npos ? nullptr : find_section(name.substr(0, dot));
  if (!s)
    throw InputError(kSetFile, name, value,
                     "expected section.key with a section among " + section_names());
  const std::string key = name.substr(dot + 1);
  if (!has_key(*s, key))
    throw InputError(kSetFile, name, value,
                     "unknown key; accepted keys of [" + std::string(s->name) + "]: " +
                         join(s->keys));
  toml::node* section = root.get(s->name);
  if (!section) section = root.insert_or_assign(s->name, toml::table{}).first->second.as_table();
  toml::table* table = section->as_table();
  assert(table);  // non-table sections were rejected before the overrides
  try {
    toml::table parsed = toml::parse("v = " + value);
    if (parsed.size() == 1 && parsed.contains("v")) {
      table->insert_or_assign(key, std::move(*parsed.get("v")));
      return name;
    }
  } catch (const toml::parse_error&) {
    // Not a TOML value: the text itself, as a string (so that method=fire works unquoted).
  }
  table->insert_or_assign(key, value);
  return name;
}

}  // namespace

CaseSpec parse_case(const std::string& text, const std::string& path,
                    const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& at = e.source().begin;
    throw InputError(path,
                     "line " + std::to_string(at.line) + ", column " + std::to_string(at.column),
                     source_line(text, at.line),
                     "TOML syntax: " + std::string(e.description()));
  }

  for (auto&& [key, node] : root) {
    const std::string name(key.str());
    if (!find_section(name))
      throw InputError(path, name, node.is_table() ? "[" + name + "]" : toml_text(node),
                       "unknown section; accepted sections: " + section_names());
    if (!node.is_table())
      throw InputError(path, name, toml_text(node), "expected a table [" + name + "]");
  }

  std::set<std::string> overridden;
  for (const std::string& o : overrides) overridden.insert(apply_override(root, o));

  for (auto&& [section_key, section_node] : root) {
    const Section& s = *find_section(std::string(section_key.str()));
    for (auto&& [key, node] : *section_node.as_table())
      if (!has_key(s, std::string(key.str())))
        throw InputError(path, std::string(s.name) + "." + std::string(key.str()),
                         toml_text(node),
                         "unknown key; accepted keys of [" + std::string(s.name) + "]: " +
                             join(s.keys));
  }

  const Reader r(root, path, std::move(overridden));
  CaseSpec spec;
  spec.path = path;
  spec.container = read_container(r);
  spec.particles = read_particles(r);
  spec.material = read_material(r);
  spec.loading = read_loading(r, spec.container.shape);
  spec.solver = read_solver(r);
  spec.output = read_output(r);
  spec.text = serialise(root);
  return spec;
}

CaseSpec read_case(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "case file", path, "cannot be opened for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "case file", path, "cannot be read");
  return parse_case(text.str(), path, overrides);
}

std::string final_case_text(const CaseSpec& spec, const Container& c,
                            const std::string& particles_file) {
  toml::table container;
  if (c.shape == ContainerShape::Cylinder) {
    assert(c.lo.z() == 0.0);
    container.insert("shape", "cylinder");
    container.insert("radius", c.radius);
    container.insert("z_top", c.hi.z());
  } else {
    const Vec3 size = c.hi - c.lo;
    assert(c.lo.z() == 0.0);
    assert(std::abs(c.lo.x() + c.hi.x()) <= 1e-12 * size.x());
    assert(std::abs(c.lo.y() + c.hi.y()) <= 1e-12 * size.y());
    container.insert("shape", "box");
    container.insert("size", toml::array{size.x(), size.y(), size.z()});
  }

  toml::table particles;
  particles.insert("file", particles_file);

  const Material& m = spec.material;
  toml::table material;
  material.insert("hardness", m.hardness);
  material.insert("bulk_modulus", m.bulk_modulus);
  material.insert("alpha", m.alpha);
  material.insert("beta", m.beta);
  material.insert("porosity", m.porosity);
  material.insert("densification", m.densification);

  const LoadingSpec& l = spec.loading;
  toml::table loading;
  loading.insert("control", to_string(l.control));
  if (l.control == Control::Force)
    loading.insert("target_pressure", l.target_pressure);
  else
    loading.insert("target_solid_fraction", l.target_solid_fraction);
  loading.insert("increments", static_cast<std::int64_t>(l.increments));
  if (l.adaptive) {
    loading.insert("adaptive", true);
    loading.insert("min_step", l.min_step);
    loading.insert("max_step", l.max_step);
  }
  if (c.shape == ContainerShape::Box && l.control == Control::Displacement)
    loading.insert("strain_ratio", toml::array{l.strain_ratio.x(), l.strain_ratio.y(),
                                               l.strain_ratio.z()});

  const SolverSpec& s = spec.solver;
  toml::table solver;
  solver.insert("method", to_string(s.method));
  solver.insert("tolerance", s.tolerance);
  solver.insert("stagger", to_string(s.stagger));
  solver.insert("stagger_tol", s.stagger_tol);
  solver.insert("max_passes", static_cast<std::int64_t>(s.max_passes));
  if (s.max_seconds > 0.0) solver.insert("max_seconds", s.max_seconds);
  solver.insert("max_iterations", static_cast<std::int64_t>(s.max_iterations));
  solver.insert("neighbor_skin", s.neighbor_skin);
  solver.insert("cap_fast_path", s.cap_fast_path);
  solver.insert("reuse_factorization", s.reuse_factorization);
  solver.insert("linearised_volumes", s.linearised_volumes);
  solver.insert("local_cells", s.local_cells);
  solver.insert("cell_topology", s.cell_topology);
  solver.insert("reuse_preconditioner", s.reuse_preconditioner);
  solver.insert("preconditioner", s.preconditioner == FeedbackCoupling::exact ? "exact" : "bounded");
  solver.insert("consistent_newton", s.consistent_newton);
  solver.insert("consistent_relaxation", static_cast<std::int64_t>(s.consistent_relaxation));
  solver.insert("pass_forcing", s.pass_forcing);

  toml::table output;
  output.insert("dir", spec.output.dir);
  output.insert("vtk_every", static_cast<std::int64_t>(spec.output.vtk_every));

  toml::table root;
  root.insert("container", std::move(container));
  root.insert("particles", std::move(particles));
  root.insert("material", std::move(material));
  root.insert("loading", std::move(loading));
  root.insert("solver", std::move(solver));
  root.insert("output", std::move(output));
  return "# Final state of " + spec.path + " (ets verify reads this file).\n" + serialise(root);
}

}  // namespace ets
