// libFuzzer target: rl::decodeWeights on arbitrary bytes, once as given (the container checks) and
// once with a consistent header (the payload), then rl::checkSnapshot of what decodes against the
// fuzz learner's layout. A decoded file must encode back to the same bytes.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "e2dc/rl/weights_file.h"
#include "fuzz_setup.h"

namespace {

// Returns whether the bytes decoded, into *snap.
bool decode(const char* data, size_t size, e2dc::rl::WeightSnapshot* snap) {
  std::string error;
  if (!e2dc::rl::decodeWeights(data, size, snap, &error)) {
    if (error.empty()) {
      std::fprintf(stderr, "decodeWeights refused without a message\n");
      std::abort();
    }
    return false;
  }
  if (!e2dc::rl::checkSnapshot(*snap, e2dc::fuzz::learnerLayout(), &error) && error.empty()) {
    std::fprintf(stderr, "checkSnapshot refused without a message\n");
    std::abort();
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  e2dc::rl::WeightSnapshot snap;
  decode(reinterpret_cast<const char*>(data), size, &snap);
  static std::vector<char> fixed;
  if (!e2dc::fuzz::withConsistentHeader(data, size, &fixed)) return 0;
  if (!decode(fixed.data(), fixed.size(), &snap)) return 0;
  const std::vector<char> again = e2dc::rl::encodeWeights(snap);
  if (again.size() != fixed.size() || std::memcmp(again.data(), fixed.data(), again.size()) != 0) {
    std::fprintf(stderr, "a decoded weights file encodes to other bytes (%zu, was %zu)\n",
                 again.size(), fixed.size());
    std::abort();
  }
  return 0;
}
