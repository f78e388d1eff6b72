#include "e2dc/rl/replay_audit.h"

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

namespace e2dc {
namespace rl {

namespace {

void hashFloats(const float* p, int n, uint64_t* h) {
  const unsigned char* b = reinterpret_cast<const unsigned char*>(p);
  for (size_t i = 0; i < static_cast<size_t>(n) * sizeof(float); ++i) {
    *h ^= b[i];
    *h *= 0x100000001b3ULL;  // FNV-1a
  }
}

bool sameFloats(const float* a, const float* b, int n) {
  return std::memcmp(a, b, static_cast<size_t>(n) * sizeof(float)) == 0;
}

}  // namespace

int64_t duplicateTransitions(const ReplayBuffer& r) {
  const int O = r.obsDim(), A = r.actDim();
  std::vector<std::pair<uint64_t, int64_t>> keys(static_cast<size_t>(r.size()));
  for (int64_t i = 0; i < r.size(); ++i) {
    uint64_t h = 0xcbf29ce484222325ULL;
    const float reward = r.rewardAt(i), terminal = r.terminalAt(i) ? 1.f : 0.f;
    hashFloats(r.obsAt(i), O, &h);
    hashFloats(r.actionAt(i), A, &h);
    hashFloats(&reward, 1, &h);
    hashFloats(r.nextObsAt(i), O, &h);
    hashFloats(&terminal, 1, &h);
    keys[static_cast<size_t>(i)] = {h, i};
  }
  std::sort(keys.begin(), keys.end());
  auto same = [&](int64_t i, int64_t j) {
    return sameFloats(r.obsAt(i), r.obsAt(j), O) && sameFloats(r.actionAt(i), r.actionAt(j), A) &&
           r.rewardAt(i) == r.rewardAt(j) && sameFloats(r.nextObsAt(i), r.nextObsAt(j), O) &&
           r.terminalAt(i) == r.terminalAt(j);
  };
  int64_t duplicates = 0;
  // Within a run of equal hashes, a transition equal to any earlier one of the run is a copy.
  for (size_t begin = 0; begin < keys.size();) {
    size_t end = begin + 1;
    while (end < keys.size() && keys[end].first == keys[begin].first) ++end;
    for (size_t k = begin + 1; k < end; ++k) {
      bool copy = false;
      for (size_t j = begin; j < k && !copy; ++j) copy = same(keys[j].second, keys[k].second);
      if (copy) ++duplicates;
    }
    begin = end;
  }
  return duplicates;
}

}  // namespace rl
}  // namespace e2dc
