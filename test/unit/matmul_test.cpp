// Tests of the one matrix product: every combination of transposes, bias and accumulation against
// a plain triple loop, in float and in bfloat16 (small whole numbers, so both are exact whatever
// order the library sums in), run after run bit-identical, and the float -> bfloat16 rounding.
#include "e2dc/nn/matmul.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "e2dc/util/rng.h"
#include "e2dc/util/threads.h"

namespace e2dc {
namespace nn {
namespace {

std::vector<float> wholeNumbers(size_t n, Rng& rng) {
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(std::floor(rng.uniform(-3, 4)));
  return v;
}

// C = op(A) op(B) [+ bias] [+ C], in double.
std::vector<double> reference(const MatMulShape& s, const std::vector<float>& a,
                              const std::vector<float>& b, const std::vector<float>& bias,
                              const std::vector<float>& c0) {
  std::vector<double> c(static_cast<size_t>(s.m) * s.n);
  for (int i = 0; i < s.m; ++i) {
    for (int j = 0; j < s.n; ++j) {
      double sum = s.bias ? bias[j] : 0.0;
      if (s.accumulate) sum += c0[static_cast<size_t>(i) * s.n + j];
      for (int p = 0; p < s.k; ++p) {
        const float x = s.transA ? a[static_cast<size_t>(p) * s.m + i] : a[i * s.k + p];
        const float y = s.transB ? b[static_cast<size_t>(j) * s.k + p] : b[p * s.n + j];
        sum += static_cast<double>(x) * y;
      }
      c[static_cast<size_t>(i) * s.n + j] = sum;
    }
  }
  return c;
}

struct Scratchpad {
  explicit Scratchpad(size_t bytes)
      : p(bytes ? std::aligned_alloc(64, (bytes + 63) / 64 * 64) : nullptr, std::free) {}
  std::unique_ptr<void, void (*)(void*)> p;
};

void expectProduct(const MatMulShape& s) {
  SCOPED_TRACE(::testing::Message()
               << "m " << s.m << " n " << s.n << " k " << s.k << " transA " << s.transA
               << " transB " << s.transB << " bias " << s.bias << " accumulate " << s.accumulate
               << " bfloat16 " << (s.precision == Precision::kBfloat16));
  Rng rng(static_cast<uint64_t>(s.m * 1000 + s.n * 10 + s.k));
  const std::vector<float> a = wholeNumbers(static_cast<size_t>(s.m) * s.k, rng);
  const std::vector<float> b = wholeNumbers(static_cast<size_t>(s.k) * s.n, rng);
  const std::vector<float> bias = wholeNumbers(s.n, rng);
  const std::vector<float> c0 = wholeNumbers(static_cast<size_t>(s.m) * s.n, rng);
  const MatMul mm(s);
  EXPECT_EQ(mm.threads(), threads());
  EXPECT_NE(mm.implementation(), nullptr);
  Scratchpad pad(mm.scratchpadBytes());
  std::vector<uint16_t> a16(a.size()), b16(b.size());
  toBfloat16(a.data(), a.size(), a16.data());
  toBfloat16(b.data(), b.size(), b16.data());
  const bool bf16 = s.precision == Precision::kBfloat16;
  const void* pa = bf16 ? static_cast<const void*>(a16.data()) : a.data();
  const void* pb = bf16 ? static_cast<const void*>(b16.data()) : b.data();
  std::vector<float> c = c0;
  mm.run(pa, pb, s.bias ? bias.data() : nullptr, c.data(), pad.p.get());
  const std::vector<double> want = reference(s, a, b, bias, c0);
  for (size_t i = 0; i < c.size(); ++i) ASSERT_EQ(c[i], want[i]) << "element " << i;
  std::vector<float> again = c0;
  mm.run(pa, pb, s.bias ? bias.data() : nullptr, again.data(), pad.p.get());
  EXPECT_EQ(std::memcmp(again.data(), c.data(), c.size() * sizeof(float)), 0);
}

TEST(MatMul, EveryVariantAgainstATripleLoop) {
  for (Precision precision : {Precision::kFloat, Precision::kBfloat16})
    for (int flags = 0; flags < 16; ++flags) {
      MatMulShape s;
      s.m = 7;
      s.n = 5;
      s.k = 37;
      s.transA = flags & 1;
      s.transB = flags & 2;
      s.bias = flags & 4;
      s.accumulate = flags & 8;
      s.precision = precision;
      expectProduct(s);
    }
}

TEST(MatMul, OddAndLargerShapes) {
  for (const auto& mnk : {std::vector<int>{1, 1, 1}, {64, 96, 128}, {3, 130, 17}}) {
    MatMulShape s;
    s.m = mnk[0];
    s.n = mnk[1];
    s.k = mnk[2];
    s.bias = true;
    expectProduct(s);
  }
}

TEST(MatMul, TheShapeItWasMadeFor) {
  MatMulShape s;
  s.m = 2;
  s.n = 3;
  s.k = 4;
  s.transB = true;
  const MatMul mm(s);
  EXPECT_EQ(mm.shape().m, 2);
  EXPECT_EQ(mm.shape().n, 3);
  EXPECT_EQ(mm.shape().k, 4);
  EXPECT_TRUE(mm.shape().transB);
  MatMul moved = MatMul(s);
  EXPECT_EQ(moved.shape().k, 4);
}

float fromBfloat16(uint16_t h) {
  const uint32_t u = static_cast<uint32_t>(h) << 16;
  float x;
  std::memcpy(&x, &u, 4);
  return x;
}

TEST(MatMul, BfloatRoundsToNearestEven) {
  EXPECT_EQ(toBfloat16(1.0f), 0x3f80);
  EXPECT_EQ(toBfloat16(-2.0f), 0xc000);
  // 1 + 2^-8 lies halfway between 1 and 1 + 2^-7: to the even one, 1.
  EXPECT_EQ(fromBfloat16(toBfloat16(1.0f + std::ldexp(1.0f, -8))), 1.0f);
  // 1 + 3 * 2^-8 lies halfway between 1 + 2^-7 and 1 + 2^-6: to the even one, 1 + 2^-6.
  EXPECT_EQ(fromBfloat16(toBfloat16(1.0f + 3 * std::ldexp(1.0f, -8))), 1.0f + std::ldexp(1.0f, -6));
  // Just above halfway rounds up.
  EXPECT_EQ(fromBfloat16(toBfloat16(1.0f + std::ldexp(1.0f, -8) + std::ldexp(1.0f, -20))),
            1.0f + std::ldexp(1.0f, -7));
  EXPECT_TRUE(std::isnan(fromBfloat16(toBfloat16(NAN))));
  EXPECT_EQ(fromBfloat16(toBfloat16(INFINITY)), INFINITY);
  // The array version is the scalar one, on a length that is split across threads.
  Rng rng(9);
  std::vector<float> x(300000);
  for (auto& v : x) v = static_cast<float>(rng.normal());
  std::vector<uint16_t> out(x.size());
  toBfloat16(x.data(), x.size(), out.data());
  for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(out[i], toBfloat16(x[i])) << i;
}

}  // namespace
}  // namespace nn
}  // namespace e2dc
