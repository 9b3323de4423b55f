// The plain C++ kernel family: compiled with the build's baseline flags (SSE2 on x86-64), it runs on
// any CPU, and is the reference the wider families are checked against.
//
// Register tile 4 x 8: 8 SSE accumulators of the 16 xmm registers, written as plain loops that the
// compiler vectorises.
#include "portable_loops.h"

namespace corimp::nn {
namespace {

constexpr Index kMr = 4;
constexpr Index kNr = 8;

void micro(Index kc, const float* __restrict ap, const float* __restrict bp, float* c, Index ldc, Index rows,
           Index cols, float beta) {
  float acc[kMr * kNr] = {};
  for (Index p = 0; p < kc; ++p) {
#pragma GCC unroll 4
    for (Index r = 0; r < kMr; ++r) {
      const float av = ap[r];
#pragma GCC unroll 8
      for (Index q = 0; q < kNr; ++q) acc[r * kNr + q] += av * bp[q];
    }
    ap += kMr;
    bp += kNr;
  }
  storeTile<kMr, kNr>(acc, c, ldc, rows, cols, beta);
}

}  // namespace

const Kernels kGenericKernels =
    familyTable(KernelKind::Generic, "portable C++ GEMM, 4x8 register tile",
                {kMr, kNr, 256, 24 * kMr, packAPortable<kMr>, packBPortable<kNr>, micro}, thinProductPortable<4, 2, 4>);

}  // namespace corimp::nn
