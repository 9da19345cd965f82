#pragma once
// The OpenMP thread count of the parallel kernels (potential, Hessian, Laguerre cells, state
// update), and the helpers their loops share. The only file that includes <omp.h> is
// src/parallel.cpp; the kernels use pragmas only.
//
// Determinism: every parallel loop writes per-particle results to per-particle slots, which
// are then summed (or maxed) serially in index order, so results do not depend on the thread
// count and are bit-identical to a single thread.
#include <atomic>

namespace ets {

/// Threads a parallel kernel uses: OMP_NUM_THREADS, else the number of cores; 1 without OpenMP.
int thread_count();

/// Runs at once of a many-run command (scan chains, perturbed paths): `requested` when > 0,
/// else thread_count() (every core, or OMP_NUM_THREADS).
inline int jobs_or_cores(int requested) { return requested > 0 ? requested : thread_count(); }

/// Sets the threads of later parallel kernels in this thread (omp_set_num_threads), >= 1;
/// a no-op without OpenMP.
void set_thread_count(int threads);

/// Inside a parallel region: this thread's index in [0, team_size()), and the team's size
/// (0 and 1 outside one, or without OpenMP). For loops that split work into one contiguous
/// block per thread, in thread order, so that a per-thread result can be merged in index order.
int thread_index();
int team_size();

/// Inside a parallel region: the calling thread's contiguous block [begin, end) of 0..n, the
/// blocks in thread order (thread_index()), covering 0..n.
struct Block {
  int begin = 0, end = 0;
};
inline Block thread_block(int n) {
  const long long threads = team_size(), t = thread_index();
  return {static_cast<int>(n * t / threads), static_cast<int>(n * (t + 1) / threads)};
}

/// One thread's buffer of a parallel region (e.g. a std::vector it appends to), on cache lines
/// of its own. Buffers side by side in one vector would share a line, and every append writes
/// the buffer's end pointer: false sharing, which made each thread of the frozen-pass
/// evaluation's geometry loop 1.6× slower per particle with two threads (docs/numerics.md).
template <class T>
struct alignas(64) ThreadBuffer {
  T value;
};

/// Beds smaller than this run each kernel on one thread (an OpenMP `if` clause): their
/// evaluation takes tens of µs, about what waking a sleeping thread costs, and on a machine
/// whose cores are shared a region's closing barrier can wait a whole time slice.
inline constexpr int kMinParallelParticles = 64;

/// first = min(first, i), atomically: the first failed particle of a parallel loop, whose
/// serial reduction stops there (later particles may then be skipped).
inline void lower_to(std::atomic<int>& first, int i) {
  int seen = first.load(std::memory_order_relaxed);
  while (i < seen && !first.compare_exchange_weak(seen, i, std::memory_order_relaxed)) {
  }
}

}  // namespace ets
