// A small, fully serializable random generator (xoshiro256**) so that checkpoints can carry the
// exact generator state and a resumed run draws the same numbers as an uninterrupted one.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace e2dc {

class Rng {
 public:
  static constexpr int kStateWords = 5;  // four xoshiro words + the cached normal (as bits)

  explicit Rng(uint64_t seed = 0) { seed_(seed); }

  void reseed(uint64_t seed) { seed_(seed); }

  uint64_t nextU64() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(nextU64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; the bias is below 2^-32 for n <
  // 2^32).
  uint64_t below(uint64_t n) {
    return static_cast<uint64_t>((static_cast<unsigned __int128>(nextU64()) * n) >> 64);
  }

  // Standard normal by Box-Muller; the second value of each pair is cached in the state.
  double normal() {
    if (hasCached_) {
      hasCached_ = false;
      return cached_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double th = 6.283185307179586476925 * u2;
    cached_ = r * std::sin(th);
    hasCached_ = true;
    return r * std::cos(th);
  }

  // n standard normals into out: the same values, and the same state after, as n calls of
  // normal(). The uniforms are drawn in order into `uniforms` (a workspace of at least n + 1
  // doubles); the Box-Muller transforms of large batches are split across the OpenMP team.
  template <class T>
  void normals(T* out, size_t n, double* uniforms) {
    size_t first = 0;
    if (n > 0 && hasCached_) out[first++] = static_cast<T>(normal());
    const size_t rest = n - first, pairs = (rest + 1) / 2;
    double* u = uniforms;
    for (size_t p = 0; p < pairs; ++p) {
      double u1 = uniform();
      while (u1 <= 0.0) u1 = uniform();
      u[2 * p] = u1;
      u[2 * p + 1] = uniform();
    }
    double lastSin = 0;
    const long long P = static_cast<long long>(pairs);
#pragma omp parallel for schedule(static) if (P >= 2048)
    for (long long p = 0; p < P; ++p) {
      const double r = std::sqrt(-2.0 * std::log(u[2 * p]));
      const double th = 6.283185307179586476925 * u[2 * p + 1];
      const size_t j = first + 2 * static_cast<size_t>(p);
      out[j] = static_cast<T>(r * std::cos(th));
      if (j + 1 < n)
        out[j + 1] = static_cast<T>(r * std::sin(th));
      else
        lastSin = r * std::sin(th);  // the last pair of an odd count: its second value is kept
    }
    if (rest % 2 == 1) {
      cached_ = lastSin;
      hasCached_ = true;
    }
  }

  // The whole state as words, for checkpoints. The cached-normal flag is folded into word 4's
  // companion: a NaN pattern cannot occur as a cached value, so it marks "no cached value".
  std::array<uint64_t, kStateWords> state() const {
    std::array<uint64_t, kStateWords> out{s_[0], s_[1], s_[2], s_[3], kNoCache};
    if (hasCached_) {
      uint64_t bits;
      static_assert(sizeof(bits) == sizeof(cached_), "double is 64 bits");
      __builtin_memcpy(&bits, &cached_, sizeof(bits));
      out[4] = bits;
    }
    return out;
  }

  void setState(const std::array<uint64_t, kStateWords>& st) {
    for (int i = 0; i < 4; ++i) s_[i] = st[i];
    hasCached_ = st[4] != kNoCache;
    if (hasCached_) __builtin_memcpy(&cached_, &st[4], sizeof(cached_));
  }

  bool operator==(const Rng& o) const {
    return state() == o.state();
  }

 private:
  static constexpr uint64_t kNoCache = 0x7ff8dead0000beefULL;  // a quiet NaN no Box-Muller gives

  static uint64_t rotl(uint64_t x, int k) {
    return (x << k) | (x >> (64 - k));
  }

  void seed_(uint64_t seed) {
    // splitmix64 expands the seed into four well-mixed words.
    uint64_t z = seed;
    for (auto& w : s_) {
      z += 0x9e3779b97f4a7c15ULL;
      uint64_t x = z;
      x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
      x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
      w = x ^ (x >> 31);
    }
    hasCached_ = false;
    cached_ = 0.0;
  }

  uint64_t s_[4];
  bool hasCached_ = false;
  double cached_ = 0.0;
};

}  // namespace e2dc
