#pragma once
// Result files of a run. Every writer writes a temporary file beside the target and renames
// it into place, so a reader never sees a half-written file and an earlier result survives a
// failed write.
#include <string>
#include <vector>

#include "ets/geometry/container.h"
#include "ets/mechanics/bed.h"
#include "ets/model/material.h"

namespace ets {

/// One converged increment (curve.csv). Pressures in Pa, position in m.
struct CurveRow {
  int increment = 0;
  double punch_position = 0.0;       ///< Ztop (box: the top wall), m
  double solid_fraction = 0.0;       ///< Σ Vtrue / V_container
  double granule_fraction = 0.0;     ///< Σ V0 / V_container
  double upper_punch_pressure = 0.0;
  double lower_punch_pressure = 0.0;
  double die_wall_pressure = 0.0;    ///< box: the mean over the four side walls
  double residual_ratio = 0.0;       ///< at the reported (updated) state
  double solve_residual_ratio = 0.0; ///< what the last minimisation reached, frozen state
  double stagger_change = 0.0;       ///< largest relative change of P̄ and R in the last update
  int passes = 0;                    ///< stagger passes
  int iterations = 0;                ///< minimiser iterations, summed over passes
  int evaluations = 0;               ///< potential evaluations, summed over passes
  double seconds = 0.0;              ///< wall time of the increment
};

/// Writes `path` atomically (temporary file + rename). Throws std::runtime_error on I/O failure.
void write_file_atomic(const std::string& path, const std::string& content);

/// curve.csv; without the seconds column when !with_seconds (scans: their files are the same
/// bytes on every machine).
std::string curve_csv(const std::vector<CurveRow>& rows, bool with_seconds = true);
/// particles.csv: id,x,y,z,R0,R,V_cell,P,V_pl,filled.
std::string particles_csv(const Bed& bed, const ParticleState& state);

/// A particle file read back: the bed, and the state columns when present.
struct ParticleTable {
  Bed bed;
  ParticleState state;  ///< empty unless the file has R,V_cell,P,V_pl,filled
  std::vector<int> line;  ///< the file line of each particle's row (for errors)
};
/// Reads a CSV with at least the columns x,y,z,R0 (any order; more columns allowed).
/// Throws InputError naming the file, line and column on a malformed or non-finite value.
ParticleTable read_particles_csv(const std::string& path);

}  // namespace ets
