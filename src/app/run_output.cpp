#include "ets/app/run_output.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "ets/io/case_file.h"
#include "ets/io/plot.h"
#include "ets/io/vtk.h"

namespace ets {
namespace fs = std::filesystem;
namespace {

class Stopwatch {
 public:
  explicit Stopwatch(double& total) : total_(total), t0_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  double& total_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

RunOutput::RunOutput(const std::string& dir, const CaseSpec& spec)
    : dir_(dir), staging_(dir + ".running"), spec_(spec) {
  Stopwatch w(seconds_);
  fs::remove_all(staging_);
  fs::create_directories(staging_);
  write_file_atomic(path("case.toml"), spec.text);
}

std::string RunOutput::path(const std::string& name) const { return (fs::path(staging_) / name).string(); }

void RunOutput::write_vtu(int increment, const Bed& bed, const ParticleState& state) {
  char name[32];
  std::snprintf(name, sizeof name, "particles_%04d.vtu", increment);
  write_file_atomic(path(name), particles_vtu(bed, state));
  last_vtu_ = increment;
}

void RunOutput::on_increment(const CurveRow& row, const Bed& bed, const ParticleState& state,
                             const Container&) {
  Stopwatch w(seconds_);
  rows_.push_back(row);
  write_file_atomic(path("curve.csv"), curve_csv(rows_));
  const int every = spec_.output.vtk_every;
  if (every > 0 && row.increment % every == 0) write_vtu(row.increment, bed, state);
}

void RunOutput::finish(RunSummary summary, const Bed& bed, const ParticleState& state,
                       const Container& container) {
  {
    Stopwatch w(seconds_);
    if (!rows_.empty()) {
      if (last_vtu_ != rows_.back().increment) write_vtu(rows_.back().increment, bed, state);
      write_file_atomic(path("particles.csv"), particles_csv(bed, state));
      write_file_atomic(path("final.toml"), final_case_text(spec_, container, "particles.csv"));
      std::string error;
      if (!plot_curve(path("curve.csv"), path("curve.png"), &error))
        std::cerr << "ets: curve.png not drawn: " << error << "\n";
    }
  }
  summary.seconds.output = seconds_;
  write_file_atomic(path("summary.json"), summary_json(summary));
  fs::remove_all(dir_);
  fs::rename(staging_, dir_);
}

}  // namespace ets
