#include "e2dc/util/rng.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace e2dc {
namespace {

// Bit patterns, so that the comparison says "the same numbers", NaN or not.
template <class T>
bool sameBits(T a, T b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// Rng::normals against n calls of normal(): the same values and the same state after, for odd and
// even counts, with and without a cached second value at the start, below and above the size that
// splits the transforms across threads.
template <class T>
void expectNormalsAreNormalCalls(bool cachedFirst) {
  for (size_t n : {0, 1, 2, 7, 8, 5001, 20000}) {
    Rng a(123), b(123);
    if (cachedFirst) a.normal(), b.normal();
    std::vector<T> want(n), got(n + 1, T(-99));
    std::vector<double> uniforms(n + 1);
    for (auto& v : want) v = static_cast<T>(a.normal());
    b.normals(got.data(), n, uniforms.data());
    for (size_t i = 0; i < n; ++i)
      ASSERT_TRUE(sameBits(got[i], want[i])) << "n " << n << ", value " << i;
    EXPECT_EQ(got[n], T(-99)) << "n " << n << ": wrote past the end";
    EXPECT_TRUE(a == b) << "n " << n << ": the state after differs";
    EXPECT_TRUE(sameBits(a.normal(), b.normal())) << "n " << n << ": the next value differs";
  }
}

TEST(Rng, NormalsAreNormalCallsInDouble) {
  expectNormalsAreNormalCalls<double>(false);
  expectNormalsAreNormalCalls<double>(true);
}

TEST(Rng, NormalsAreNormalCallsInFloat) {
  expectNormalsAreNormalCalls<float>(false);
  expectNormalsAreNormalCalls<float>(true);
}

TEST(Rng, StateRoundTripsWithAndWithoutACachedNormal) {
  Rng a(5);
  for (int i = 0; i < 3; ++i) {
    Rng b;
    b.setState(a.state());
    EXPECT_TRUE(a == b);
    EXPECT_TRUE(sameBits(a.normal(), b.normal()));
    EXPECT_EQ(a.nextU64(), b.nextU64());
  }
}

}  // namespace
}  // namespace e2dc
