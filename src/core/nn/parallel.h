#pragma once
// Private to nn/: element-wise passes (bias + activation, dropout, their derivatives, Adam) split over
// the same threads as the GEMMs. Between two GEMMs of a CORIMP step the second core would otherwise
// wait on a single-threaded pass over 1024 x 1024 entries.

#include <cblas.h>
#include <omp.h>

#include <algorithm>
#include <cstddef>

namespace corimp::nn {

// Below this many entries a pass takes ~0.1 ms and waking the second thread costs more than it saves:
// the RL networks' 256 x 256 batches stay on the calling thread, CORIMP's 1024 x 1024 ones split.
constexpr std::ptrdiff_t kMinParallelEntries = std::ptrdiff_t{1} << 17;

/// The team size of every threaded pass and GEMM in nn/: as many threads as OpenBLAS is set to use
/// (OPENBLAS_NUM_THREADS / openblas_set_num_threads), so one knob governs them all.
inline int teamSize() { return std::max(1, std::min(openblas_get_num_threads(), 64)); }

/// Calls body(begin, end) on disjoint ranges that cover [0, count): one contiguous range per thread,
/// cut at multiples of `grain`, when `entries` (the size of the pass) is large enough; otherwise once
/// on the calling thread.
template <class Body>
void parallelRanges(std::ptrdiff_t count, std::ptrdiff_t entries, std::ptrdiff_t grain, const Body& body) {
  const int threads = entries < kMinParallelEntries ? 1 : teamSize();
  if (threads == 1 || count <= grain) {
    if (count > 0) body(std::ptrdiff_t{0}, count);
    return;
  }
#pragma omp parallel num_threads(threads)
  {
    const std::ptrdiff_t team = omp_get_num_threads();
    const std::ptrdiff_t share = ((count + team - 1) / team + grain - 1) / grain * grain;
    const std::ptrdiff_t begin = std::min(count, omp_get_thread_num() * share);
    const std::ptrdiff_t end = std::min(count, begin + share);
    if (begin < end) body(begin, end);
  }
}

}  // namespace corimp::nn
