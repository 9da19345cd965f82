#include "ets/solve/symmetric_assembly.h"

#include <algorithm>
#include <cassert>

#include "ets/parallel.h"

namespace ets {
namespace {

struct Entry {  // an index (a column in a row, or a row in a column) and its value
  int index;
  double value;
};

}  // namespace

// Four phases, the steps of Eigen's serial path (setFromTriplets, a transposed copy, the sum):
// 1. the triplets bucketed by row, each thread placing one contiguous block of parts, so that
//    a row holds its triplets in the order of the parts;
// 2. per row, each column's duplicates summed into its first entry in that order, then the
//    row sorted by column: A by rows;
// 3. A by columns, each thread placing a contiguous block of rows, so that the rows of a
//    column ascend;
// 4. per column c, A's column c and A's row c (Aᵀ's column c) merged, counted first, then
//    written into the result's arrays.
Eigen::SparseMatrix<double> symmetric_part(const std::vector<Triplets>& parts, int size) {
  const int n = static_cast<int>(parts.size());
  std::vector<int> row_start(size + 1, 0), row_count(size, 0), column_start(size + 1, 0);
  std::vector<int> out_start(size + 1, 0);
  std::vector<Entry> by_row, by_column;
  std::vector<ThreadBuffer<std::vector<int>>> counts;
  Eigen::SparseMatrix<double> S(size, size);

  // Column c of ½(A + Aᵀ) with Eigen's arithmetic: ½(A_rc + A_cr), 0 for a side not held.
  // Written to (index, value) when given; returns the count.
  auto merge = [&](int c, int* index, double* value) {
    const Entry* a = by_column.data() + column_start[c];
    const Entry* const a_end = by_column.data() + column_start[c + 1];
    const Entry* b = by_row.data() + row_start[c];
    const Entry* const b_end = b + row_count[c];
    int m = 0;
    for (; a != a_end || b != b_end; ++m) {
      int r;
      double v;
      if (b == b_end || (a != a_end && a->index < b->index)) {
        r = a->index;
        v = 0.5 * (a->value + 0.0);
        ++a;
      } else if (a == a_end || b->index < a->index) {
        r = b->index;
        v = 0.5 * (0.0 + b->value);
        ++b;
      } else {
        r = a->index;
        v = 0.5 * (a->value + b->value);
        ++a;
        ++b;
      }
      if (index) {
        index[m] = r;
        value[m] = v;
      }
    }
    return m;
  };

#pragma omp parallel if (n >= kMinParallelParticles)
  {
#pragma omp single
    counts.resize(team_size());
    std::vector<int>& mine = counts[thread_index()].value;

    // 1. By row, in the order of the parts.
    mine.assign(size, 0);
    const Block parts_block = thread_block(n);
    for (int p = parts_block.begin; p < parts_block.end; ++p)
      for (const Eigen::Triplet<double>& e : parts[p]) {
        assert(e.row() >= 0 && e.row() < size && e.col() >= 0 && e.col() < size);
        ++mine[e.row()];
      }
    counting_offsets(counts, row_start, size, [&](int total) { by_row.resize(total); });
    for (int p = parts_block.begin; p < parts_block.end; ++p)
      for (const Eigen::Triplet<double>& e : parts[p]) by_row[mine[e.row()]++] = {e.col(), e.value()};
#pragma omp barrier

    // 2. Duplicates summed in order, each row then sorted (its columns now unique).
    std::vector<int> slot(size, -1);  // where a column of the current row sits
#pragma omp for schedule(dynamic, 64)
    for (int r = 0; r < size; ++r) {
      const int first = row_start[r];
      int end = first;
      for (int k = first; k < row_start[r + 1]; ++k) {
        const Entry e = by_row[k];
        if (slot[e.index] >= 0) {
          by_row[slot[e.index]].value = by_row[slot[e.index]].value + e.value;
        } else {
          slot[e.index] = end;
          by_row[end++] = e;
        }
      }
      for (int k = first; k < end; ++k) slot[by_row[k].index] = -1;
      row_count[r] = end - first;
      std::sort(by_row.begin() + first, by_row.begin() + end,
                [](const Entry& x, const Entry& y) { return x.index < y.index; });
    }

    // 3. By column, rows ascending.
    mine.assign(size, 0);
    const Block rows_block = thread_block(size);
    for (int r = rows_block.begin; r < rows_block.end; ++r)
      for (int k = row_start[r]; k < row_start[r] + row_count[r]; ++k) ++mine[by_row[k].index];
    counting_offsets(counts, column_start, size, [&](int total) { by_column.resize(total); });
    for (int r = rows_block.begin; r < rows_block.end; ++r)
      for (int k = row_start[r]; k < row_start[r] + row_count[r]; ++k)
        by_column[mine[by_row[k].index]++] = {r, by_row[k].value};
#pragma omp barrier

    // 4. The merge: counted, then written.
#pragma omp for schedule(static)
    for (int c = 0; c < size; ++c) out_start[c + 1] = merge(c, nullptr, nullptr);
#pragma omp single
    {
      for (int c = 0; c < size; ++c) out_start[c + 1] += out_start[c];
      S.resizeNonZeros(out_start[size]);
      std::copy(out_start.begin(), out_start.end(), S.outerIndexPtr());
    }
#pragma omp for schedule(static)
    for (int c = 0; c < size; ++c)
      merge(c, S.innerIndexPtr() + out_start[c], S.valuePtr() + out_start[c]);
  }
  return S;
}

}  // namespace ets
