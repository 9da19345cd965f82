// Names of the minimiser outcomes, for summaries and logs (the only place they become strings).
#include "ets/solve/minimizer.h"

namespace ets {

const char* to_string(Termination t) {
  switch (t) {
    case Termination::Converged: return "converged";
    case Termination::MaxIterations: return "max_iterations";
    case Termination::Stalled: return "stalled";
    case Termination::NonFinite: return "non_finite";
    case Termination::Failed: return "failed";
  }
  return "unknown";
}

}  // namespace ets
