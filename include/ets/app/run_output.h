#pragma once
// The files of one run. They are written into DIR.running/ as the run goes (each file
// atomically), and the folder is renamed to DIR when the run ends, converged or not: an
// earlier result in DIR is replaced only by a complete new one, and a crashed run never
// leaves a DIR that claims success.
#include <string>
#include <vector>

#include "ets/io/case_spec.h"
#include "ets/io/summary.h"
#include "ets/protocol/load_stepping.h"

namespace ets {

class RunOutput : public IncrementObserver {
 public:
  /// Creates (empties) DIR.running and writes case.toml there. `increments` sets the VTK
  /// numbering width.
  RunOutput(const std::string& dir, const CaseSpec& spec);

  /// Appends the row and rewrites curve.csv; writes particles_NNNN.vtu every vtk_every.
  void on_increment(const CurveRow& row, const Bed& bed, const ParticleState& state,
                    const Container& container) override;

  /// Writes particles.csv, the final .vtu, final.toml, summary.json and curve.png, then moves
  /// the folder into place. `summary.seconds.output` is filled in here.
  void finish(RunSummary summary, const Bed& bed, const ParticleState& state,
              const Container& container);

  const std::vector<CurveRow>& rows() const { return rows_; }
  const std::string& dir() const { return dir_; }
  double seconds() const { return seconds_; }

 private:
  std::string path(const std::string& name) const;
  void write_vtu(int increment, const Bed& bed, const ParticleState& state);

  std::string dir_, staging_;
  const CaseSpec& spec_;
  std::vector<CurveRow> rows_;
  int last_vtu_ = -1;
  double seconds_ = 0.0;
};

}  // namespace ets
