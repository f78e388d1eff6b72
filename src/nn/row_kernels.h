// Helpers of the per-row kernels (LayerNorm and what fuses with it): a row as an Eigen array of
// a compile-time width, the dispatch to those widths, and the row groups the kernels step
// through. Private to src/nn.
#pragma once

#include <omp.h>

#include <Eigen/Core>

#include <algorithm>

#include <cmath>
#include <cstddef>
#include <type_traits>

namespace e2dc {
namespace nn {
namespace rows {

// One row as an Eigen array of N entries, N a compile-time width or Eigen::Dynamic. With the width
// known, Eigen unrolls a row's reductions and keeps the row in registers from one step to the
// next, about twice as fast as the dynamic loops at the critic's widths.
template <class T, int N>
using Row = Eigen::Map<Eigen::Array<T, 1, N>, Eigen::Unaligned>;
template <class T, int N>
using ConstRow = Eigen::Map<const Eigen::Array<T, 1, N>, Eigen::Unaligned>;

template <int N>
using Width = std::integral_constant<int, N>;

// Calls f(Width<N>()) with N the compile-time width for the widths the networks use (the paper's
// 256, the studies' 64, and 32 and 128 between), else Eigen::Dynamic.
template <class F>
void withWidth(int n, F&& f) {
  switch (n) {
    case 32:
      return f(Width<32>());
    case 64:
      return f(Width<64>());
    case 128:
      return f(Width<128>());
    case 256:
      return f(Width<256>());
    default:
      return f(Width<Eigen::Dynamic>());
  }
}

// Rows advance kGroup at a time, stage by stage: a row's statistics are a chain of dependent
// reductions, a square root and a division, and independent rows side by side keep the core busy
// meanwhile (twice as fast again at width 64). Each row gets the same operations as alone, so the
// grouping changes no bits.
constexpr int kGroup = 8;

// Floats per thread for n floats of per-thread sums, rounded up so that each thread's block has
// cache lines of its own.
inline size_t perThreadStride(size_t n) {
  return (n + 15) / 16 * 16;
}

// Row counts from which a kernel splits its groups across threads.
constexpr int kParallelRows = 512;

// LayerNorm's statistics over G rows from r0 of x (rows of n): each row is normalised in place
// (xhat), rstd receives 1/sqrt(var + eps), then each row's xhat goes to then(r, xhat) while it is
// still in registers.
template <int N, int G, class T, class Then>
inline void normaliseGroup(T* x, T* rstd, int r0, int n, T eps, Then&& then) {
  const T invN = T(1) / T(n);
  T rs[G];
  for (int j = 0; j < G; ++j) {
    Row<T, N> xr(x + static_cast<size_t>(r0 + j) * n, n);
    const T mean = xr.sum() * invN;
    xr -= mean;
    rs[j] = xr.square().sum() * invN + eps;
  }
  for (int j = 0; j < G; ++j) rstd[r0 + j] = rs[j] = T(1) / std::sqrt(rs[j]);
  for (int j = 0; j < G; ++j) {
    Row<T, N> xr(x + static_cast<size_t>(r0 + j) * n, n);
    xr *= rs[j];
    then(r0 + j, xr);
  }
}

// LayerNorm's backward over G rows from r0 (rows of n), xhat and rstd those of the forward. For
// row r, grad(r, d, xhat) fills d (n entries at into(j)) with the gradient of the norm's output
// gamma * xhat + beta; dgamma and dbeta (unless dg is null) sum it row by row in order; d then
// becomes the gradient of the norm's input, which then(r, d) sees while it is in cache.
template <int N, int G, class T, class Into, class Grad, class Then>
inline void normBackwardGroup(const T* xhat, const T* rstd, int r0, int n, const T* g, T* dg, T* db,
                              Into&& into, Grad&& grad, Then&& then) {
  ConstRow<T, N> gamma(g, n);
  const T invN = T(1) / T(n);
  T meanD[G], meanDX[G];
  for (int j = 0; j < G; ++j) {
    const int r = r0 + j;
    ConstRow<T, N> xr(xhat + static_cast<size_t>(r) * n, n);
    Row<T, N> d(into(j), n);
    grad(r, d, xr);
    if (dg) {
      Row<T, N>(dg, n) += d * xr;
      Row<T, N>(db, n) += d;
    }
    d *= gamma;  // now d xhat
    meanD[j] = d.sum() * invN;
    meanDX[j] = (d * xr).sum() * invN;
  }
  for (int j = 0; j < G; ++j) {
    const int r = r0 + j;
    ConstRow<T, N> xr(xhat + static_cast<size_t>(r) * n, n);
    Row<T, N> d(into(j), n);
    d = rstd[r] * (d - meanD[j] - xr * meanDX[j]);
    then(r, d);
  }
}

// Threads for a kernel over `rows` rows: the caller's OpenMP count (at most maxThreads, what its
// per-thread sums were sized for) from kParallelRows rows, else one.
inline int teamSize(int rows, int maxThreads) {
  return rows >= kParallelRows ? std::min(omp_get_max_threads(), maxThreads) : 1;
}

}  // namespace rows
}  // namespace nn
}  // namespace e2dc

// A group's code is long once Eigen unrolls it, and the compiler would call the row reductions
// and the activation out of line; flattening keeps a group one piece of straight-line code.
#if defined(__GNUC__)
#define E2DC_FLATTEN __attribute__((flatten))
#else
#define E2DC_FLATTEN
#endif
