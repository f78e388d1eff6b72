#include "e2dc/nn/linear.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "e2dc/nn/matmul.h"
#include "e2dc/nn/matrix.h"
#include "e2dc/util/aligned_vector.h"
#include "e2dc/util/threads.h"
#include "e2dc/util/time_split.h"

namespace e2dc {
namespace nn {

// The oneDNN products of one float Linear: a set of three per (rows, threads, precision), the
// scratchpad they share (they run one after another) and the bf16 operand copies.
struct LinearKernels {
  struct Set {
    int rows = 0, threads = 0;
    Precision precision = Precision::kFloat;
    MatMul forward, inputGrad, weightGrad;
  };
  // Row counts a network uses are few (batch, batch x fractions, ...); beyond this many, the
  // oldest set is dropped.
  static constexpr size_t kMaxSets = 8;
  std::vector<Set> sets;
  AlignedVector<unsigned char> scratch;
  AlignedVector<uint16_t> xb, dyb, wb;
  const float* xbSource = nullptr;  // the x whose bf16 copy xb holds
  int xbRows = 0;
};

template <class T>
Linear<T>::Linear() = default;
template <class T>
Linear<T>::Linear(Linear&&) noexcept = default;
template <class T>
Linear<T>& Linear<T>::operator=(Linear&&) noexcept = default;
template <class T>
Linear<T>::~Linear() = default;

template <class T>
Linear<T>::Linear(ParamSet<T>* params, const std::string& name, int in, int out)
    : ps_(params), in_(in), out_(out) {
  wOff_ = params->add(name + ".weight", out, in);
  bOff_ = params->add(name + ".bias", 1, out);
  if constexpr (std::is_same_v<T, float>) kernels_ = std::make_unique<LinearKernels>();
}

template <class T>
void Linear<T>::initUniform(Rng& rng, double wBound, double bBound) {
  T* w = weight();
  for (int i = 0; i < in_ * out_; ++i) w[i] = static_cast<T>(rng.uniform(-wBound, wBound));
  T* b = bias();
  for (int i = 0; i < out_; ++i) b[i] = static_cast<T>(rng.uniform(-bBound, bBound));
}

template <class T>
void Linear<T>::initDefault(Rng& rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_));
  initUniform(rng, bound, bound);
}

template <class T>
void Linear<T>::initRlkitHidden(Rng& rng) {
  initUniform(rng, 1.0 / std::sqrt(static_cast<double>(out_)), 0.0);
  setBias(T(0.1));
}

template <class T>
void Linear<T>::setBias(T value) {
  T* b = bias();
  for (int i = 0; i < out_; ++i) b[i] = value;
}

namespace {

// Products worth splitting across threads (multiply-adds); smaller ones run on one thread.
constexpr double kParallelWork = 2e6;

// Runs f(begin, end) on contiguous chunks of [0, n), one per thread, with boundaries on multiples
// of 16 rows. Each chunk is an independent single-threaded Eigen product (Eigen does not nest
// threads), which packs its blocks on the stack: no heap allocation, whatever the thread count,
// and the same bits for a given thread count.
template <class F>
void forChunks(int n, double work, F f) {
  const int t = threads();
  if (t <= 1 || work < kParallelWork || n < 32) {
    f(0, n);
    return;
  }
#pragma omp parallel num_threads(t)
  {
    const int p = omp_get_num_threads(), i = omp_get_thread_num();
    const int per = ((n + p - 1) / p + 15) / 16 * 16;
    const int a = std::min(n, i * per), b = std::min(n, a + per);
    if (b > a) f(a, b);
  }
}

// Products on oneDNN: enough rows and both widths; the rest (the critic's 1-wide output, the
// policy's heads, single decisions) are too small to gain from it.
bool onOneDnn(int rows, int in, int out) {
  return rows >= 32 && in >= 16 && out >= 16;
}

// The set of products for this row count at the current threads and precision, made if missing.
LinearKernels::Set& kernelSet(LinearKernels& k, int rows, int in, int out, Precision precision) {
  const int t = threads();
  for (auto& s : k.sets)
    if (s.rows == rows && s.threads == t && s.precision == precision) return s;
  if (k.sets.size() >= LinearKernels::kMaxSets) k.sets.erase(k.sets.begin());
  k.sets.reserve(LinearKernels::kMaxSets);  // references to a set stay valid while it is kept
  LinearKernels::Set s;
  s.rows = rows;
  s.threads = t;
  s.precision = precision;
  MatMulShape f;  // y = x W^T + b: W is stored (out x in), i.e. op(B) = W^T
  f.m = rows, f.k = in, f.n = out, f.transB = true, f.bias = true, f.precision = precision;
  MatMulShape d;  // dx = dy W
  d.m = rows, d.k = out, d.n = in, d.precision = precision;
  MatMulShape w;  // dW += dy^T x: dy is stored (rows x out), i.e. op(A) = dy^T
  w.m = out, w.k = rows, w.n = in, w.transA = true, w.accumulate = true, w.precision = precision;
  s.forward = MatMul(f);
  s.inputGrad = MatMul(d);
  s.weightGrad = MatMul(w);
  const size_t scratch = std::max(
      {s.forward.scratchpadBytes(), s.inputGrad.scratchpadBytes(), s.weightGrad.scratchpadBytes()});
  if (scratch > k.scratch.size()) k.scratch.resize(scratch);
  if (precision == Precision::kBfloat16) {
    const size_t r = rows;
    if (k.xb.size() < r * in) k.xb.resize(r * in);
    if (k.dyb.size() < r * out) k.dyb.resize(r * out);
    if (k.wb.size() < static_cast<size_t>(in) * out) k.wb.resize(static_cast<size_t>(in) * out);
    k.xbSource = nullptr;
  }
  k.sets.push_back(std::move(s));
  return k.sets.back();
}

}  // namespace

template <class T>
void Linear<T>::prepare(int rows) {
  if constexpr (std::is_same_v<T, float>) {
    if (onOneDnn(rows, in_, out_)) kernelSet(*kernels_, rows, in_, out_, ps_->precision());
  }
}

template <class T>
void Linear<T>::forward(const T* x, int rows, T* y) const {
  if constexpr (std::is_same_v<T, float>) {
    if (onOneDnn(rows, in_, out_)) {
      LinearKernels& k = *kernels_;
      const Precision p = ps_->precision();
      const auto& s = kernelSet(k, rows, in_, out_, p);
      if (p == Precision::kBfloat16) {
        toBfloat16(x, static_cast<size_t>(rows) * in_, k.xb.data());
        toBfloat16(weight(), static_cast<size_t>(in_) * out_, k.wb.data());
        k.xbSource = x;
        k.xbRows = rows;
        s.forward.run(k.xb.data(), k.wb.data(), bias(), y, k.scratch.data());
      } else {
        s.forward.run(x, weight(), bias(), y, k.scratch.data());
      }
      return;
    }
  }
  ConstMatMap<T> X(x, rows, in_);
  ConstMatMap<T> W(weight(), out_, in_);
  ConstRowVecMap<T> b(bias(), out_);
  MatMap<T> Y(y, rows, out_);
  ProductTimer timer;
  forChunks(rows, static_cast<double>(rows) * in_ * out_, [&](int r0, int r1) {
    auto Yb = Y.middleRows(r0, r1 - r0);
    Yb.noalias() = X.middleRows(r0, r1 - r0) * W.transpose();
    Yb.rowwise() += b;
  });
}

template <class T>
uint16_t* Linear<T>::bf16Input(int rows) {
  if constexpr (std::is_same_v<T, float>) {
    if (onOneDnn(rows, in_, out_) && ps_->precision() == Precision::kBfloat16) {
      kernelSet(*kernels_, rows, in_, out_, Precision::kBfloat16);
      return kernels_->xb.data();
    }
  }
  return nullptr;
}

template <class T>
void Linear<T>::forwardBf16(const T* x, int rows, T* y) {
  if constexpr (std::is_same_v<T, float>) {
    LinearKernels& k = *kernels_;
    const auto& s = kernelSet(k, rows, in_, out_, Precision::kBfloat16);
    toBfloat16(weight(), static_cast<size_t>(in_) * out_, k.wb.data());
    k.xbSource = x;
    k.xbRows = rows;
    s.forward.run(k.xb.data(), k.wb.data(), bias(), y, k.scratch.data());
  } else {
    (void)x, (void)rows, (void)y;
    throw std::logic_error("Linear::forwardBf16: no bfloat16 products in double");
  }
}

template <class T>
void Linear<T>::forwardFromBf16(const uint16_t* xb, int rows, T* y, bool convertWeights) {
  if constexpr (std::is_same_v<T, float>) {
    LinearKernels& k = *kernels_;
    const auto& s = kernelSet(k, rows, in_, out_, Precision::kBfloat16);
    if (convertWeights) toBfloat16(weight(), static_cast<size_t>(in_) * out_, k.wb.data());
    k.xbSource = nullptr;
    s.forward.run(xb, k.wb.data(), bias(), y, k.scratch.data());
  } else {
    (void)xb, (void)rows, (void)y, (void)convertWeights;
    throw std::logic_error("Linear::forwardFromBf16: no bfloat16 products in double");
  }
}

template <class T>
void Linear<T>::backwardFromBf16(const uint16_t* xb, const T* dy, int rows, T* dx, bool paramGrad,
                                 bool convertWeights) {
  if constexpr (std::is_same_v<T, float>) {
    LinearKernels& k = *kernels_;
    kernelSet(k, rows, in_, out_, Precision::kBfloat16);  // sizes dyb for these rows
    toBfloat16(dy, static_cast<size_t>(rows) * out_, k.dyb.data());
    if (paramGrad) {
      T* db = ps_->grad(bOff_);
      for (int r = 0; r < rows; ++r) {
        const T* d = dy + static_cast<size_t>(r) * out_;
        for (int o = 0; o < out_; ++o) db[o] += d[o];
      }
    }
    backwardFromBf16Grad(xb, k.dyb.data(), rows, dx, paramGrad, convertWeights);
  } else {
    (void)xb, (void)dy, (void)rows, (void)dx, (void)paramGrad, (void)convertWeights;
    throw std::logic_error("Linear::backwardFromBf16: no bfloat16 products in double");
  }
}

template <class T>
void Linear<T>::backwardFromBf16Grad(const uint16_t* xb, const uint16_t* dyb, int rows, T* dx,
                                     bool paramGrad, bool convertWeights) {
  if constexpr (std::is_same_v<T, float>) {
    LinearKernels& k = *kernels_;
    const auto& s = kernelSet(k, rows, in_, out_, Precision::kBfloat16);
    if (paramGrad) s.weightGrad.run(dyb, xb, nullptr, ps_->grad(wOff_), k.scratch.data());
    if (dx) {
      if (convertWeights) toBfloat16(weight(), static_cast<size_t>(in_) * out_, k.wb.data());
      s.inputGrad.run(dyb, k.wb.data(), nullptr, dx, k.scratch.data());
    }
  } else {
    (void)xb, (void)dyb, (void)rows, (void)dx, (void)paramGrad, (void)convertWeights;
    throw std::logic_error("Linear::backwardFromBf16Grad: no bfloat16 products in double");
  }
}

template <class T>
void Linear<T>::backward(const T* x, const T* dy, int rows, T* dx, bool paramGrad) {
  backwardImpl(x, dy, rows, dx, paramGrad, true);
}

template <class T>
void Linear<T>::backwardNoBias(const T* x, const T* dy, int rows, T* dx, bool paramGrad) {
  backwardImpl(x, dy, rows, dx, paramGrad, false);
}

template <class T>
void Linear<T>::backwardImpl(const T* x, const T* dy, int rows, T* dx, bool paramGrad,
                             bool biasGrad) {
  ConstMatMap<T> dY(dy, rows, out_);
  ConstMatMap<T> W(weight(), out_, in_);
  const double work = static_cast<double>(rows) * in_ * out_;
  bool done = false;
  if constexpr (std::is_same_v<T, float>) {
    if (onOneDnn(rows, in_, out_)) {
      LinearKernels& k = *kernels_;
      const Precision p = ps_->precision();
      const auto& s = kernelSet(k, rows, in_, out_, p);
      const void *dyOp = dy, *xOp = x, *wOp = weight();
      if (p == Precision::kBfloat16) {
        toBfloat16(dy, static_cast<size_t>(rows) * out_, k.dyb.data());
        dyOp = k.dyb.data();
        if (paramGrad && (k.xbSource != x || k.xbRows != rows)) {
          toBfloat16(x, static_cast<size_t>(rows) * in_, k.xb.data());
          k.xbSource = x;
          k.xbRows = rows;
        }
        xOp = k.xb.data();
        if (dx) toBfloat16(weight(), static_cast<size_t>(in_) * out_, k.wb.data());
        wOp = k.wb.data();
      }
      if (paramGrad) s.weightGrad.run(dyOp, xOp, nullptr, ps_->grad(wOff_), k.scratch.data());
      if (dx) s.inputGrad.run(dyOp, wOp, nullptr, dx, k.scratch.data());
      done = true;
    }
  }
  if (paramGrad && (biasGrad || !done)) {
    ProductTimer timer(!done);  // with oneDNN's product done, what is left is db
    // Split over the output units: each thread owns whole rows of dW and entries of db.
    ConstMatMap<T> X(x, rows, in_);
    MatMap<T> dW(ps_->grad(wOff_), out_, in_);
    RowVecMap<T> db(ps_->grad(bOff_), out_);
    forChunks(out_, work, [&](int o0, int o1) {
      const int n = o1 - o0;
      if (!done) dW.middleRows(o0, n).noalias() += dY.middleCols(o0, n).transpose() * X;
      // Row by row: contiguous, vectorised adds (a column-wise sum would stride across rows).
      if (!biasGrad) return;
      auto dbSeg = db.segment(o0, n);
      for (int r = 0; r < rows; ++r) dbSeg += dY.row(r).segment(o0, n);
    });
  }
  if (dx && !done) {
    MatMap<T> dX(dx, rows, in_);
    ProductTimer timer;
    forChunks(rows, work, [&](int r0, int r1) {
      dX.middleRows(r0, r1 - r0).noalias() = dY.middleRows(r0, r1 - r0) * W;
    });
  }
}

template class Linear<float>;
template class Linear<double>;

}  // namespace nn
}  // namespace e2dc
