// The OpenMP adapter: thread count queries and settings (the kernels use pragmas only).
#include "ets/parallel.h"

#include <cassert>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace ets {

int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

int thread_index() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

void set_thread_count(int threads) {
  assert(threads >= 1);
#ifdef _OPENMP
  omp_set_num_threads(threads);
#else
  (void)threads;
#endif
}

}  // namespace ets
