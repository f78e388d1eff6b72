// One oneDNN matrix product of fixed shape on row-major float blocks, created once (primitive,
// memory descriptors, scratchpad size) and then run any number of times without allocating in
// e2dc (oneDNN 2.6 itself allocates its small argument map inside every execute; see
// inOneDnnCall()). The primitive is created for the core's thread count at construction
// (e2dc::threads()) and always runs on that many threads, so its results are bit-identical for a
// shape, a thread count and a precision.
//   C (m x n) = op(A) (m x k) * op(B) (k x n) [+ bias (1 x n)] [+ C when accumulate]
// op(A) = A (m x k, row-major) or, with transA, A stored (k x m) row-major; likewise op(B) = B
// (k x n) or, with transB, B stored (n x k). In bfloat16, A and B are bf16 (uint16_t bit
// patterns: see toBfloat16()), C and the bias f32, accumulation f32.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>

namespace e2dc {
namespace nn {

enum class Precision { kFloat, kBfloat16 };

struct MatMulShape {
  int m = 0, n = 0, k = 0;
  bool transA = false, transB = false;
  bool bias = false;
  bool accumulate = false;
  Precision precision = Precision::kFloat;
};

class MatMul {
 public:
  MatMul();
  explicit MatMul(const MatMulShape& shape);
  MatMul(MatMul&&) noexcept;
  MatMul& operator=(MatMul&&) noexcept;
  ~MatMul();

  const MatMulShape& shape() const;
  int threads() const;  // the thread count it was created for
  size_t scratchpadBytes() const;
  // oneDNN's name of the kernel it chose, e.g. "brg:avx512_core".
  const char* implementation() const;
  // a, b: float or bf16 data as the shape says; scratchpad: scratchpadBytes() bytes, 64-aligned.
  void run(const void* a, const void* b, const float* bias, float* c, void* scratchpad) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Round-to-nearest-even float -> bfloat16 (the bit pattern); NaN stays a quiet NaN.
inline uint16_t toBfloat16(float x) {
  uint32_t u;
  std::memcpy(&u, &x, 4);
  if ((u & 0x7fffffffu) > 0x7f800000u) return static_cast<uint16_t>((u >> 16) | 0x40);
  return static_cast<uint16_t>((u + 0x7fffu + ((u >> 16) & 1u)) >> 16);
}
// The same for n values, threaded for large n.
void toBfloat16(const float* x, size_t n, uint16_t* out);

// True while some thread is inside a oneDNN execute call of MatMul::run (for the malloc-hook test,
// which attributes the library's own per-call bookkeeping allocations to oneDNN).
bool inOneDnnCall();

}  // namespace nn
}  // namespace e2dc
