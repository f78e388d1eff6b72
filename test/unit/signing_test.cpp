// Tests of the weight-push tag: deterministic, verifiable with the constant-time comparison, and
// changed by a change to any single field (a transition's: transition_test).
#include "e2dc/rl/signing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace e2dc {
namespace rl {
namespace {

Key testKey(uint8_t fill = 0x5a) {
  return Key{std::vector<uint8_t>(32, fill)};
}

WeightSnapshot testSnapshot() {
  WeightSnapshot s;
  s.version = 9;
  s.layout = {{"policy/w", 2, 3, 0}, {"policy/b", 1, 2, 6}, {"z1/w", 1, 1, 8}};
  s.data = {0.5f, -1, 2, 0, 4, 5, 6, 7, 8};
  return s;
}

TEST(SignWeights, DeterministicAndVerifiable) {
  const WeightSnapshot s = testSnapshot();
  const Tag t = signWeights(testKey(), 77, 9, s);
  EXPECT_EQ(t, signWeights(testKey(), 77, 9, s));
  EXPECT_TRUE(tagMatches(t, signWeights(testKey(), 77, 9, s).data(), kTagBytes));
  // A kept signer gives the same tags, message after message.
  Hmac mac(testKey());
  EXPECT_EQ(signWeights(&mac, 77, 9, s), t);
  EXPECT_EQ(signWeights(&mac, 77, 9, s), t);
}

TEST(SignWeights, EverySingleFieldChangesTheTag) {
  const WeightSnapshot base = testSnapshot();
  const Tag t = signWeights(testKey(), 77, 9, base);
  std::vector<std::pair<std::string, std::function<void(WeightSnapshot*)>>> edits = {
      {"name", [](WeightSnapshot* s) { s->layout[1].name = "policy/c"; }},
      {"rows", [](WeightSnapshot* s) { s->layout[0].rows = 3; }},
      {"cols", [](WeightSnapshot* s) { s->layout[0].cols = 2; }},
      {"offset", [](WeightSnapshot* s) { s->layout[2].offset = 7; }},
      {"layout order", [](WeightSnapshot* s) { std::swap(s->layout[0], s->layout[1]); }},
      {"tensor removed", [](WeightSnapshot* s) { s->layout.pop_back(); }},
      {"first value", [](WeightSnapshot* s) { s->data[0] = 0.25f; }},
      {"last value", [](WeightSnapshot* s) { s->data.back() = 8.5f; }},
      // +0 and -0 compare equal as floats but are different bits, so different weights.
      {"sign of zero", [](WeightSnapshot* s) { s->data[3] = -0.0f; }},
      {"value appended", [](WeightSnapshot* s) { s->data.push_back(0); }},
      {"value removed", [](WeightSnapshot* s) { s->data.pop_back(); }},
      // A name byte moved into the next field must not give the same bytes.
      {"name boundary",
       [](WeightSnapshot* s) {
         s->layout[0].name = "policy/";
         s->layout[1].name = "wpolicy/b";
       }},
  };
  for (auto& e : edits) {
    WeightSnapshot s = testSnapshot();
    e.second(&s);
    EXPECT_NE(signWeights(testKey(), 77, 9, s), t) << e.first;
  }
  EXPECT_NE(signWeights(testKey(), 78, 9, base), t) << "run id";
  EXPECT_NE(signWeights(testKey(), 77, 10, base), t) << "version";
  EXPECT_NE(signWeights(testKey(0x5b), 77, 9, base), t) << "key";
  // snap.version is not signed: the version argument is what the message carries.
  WeightSnapshot other = base;
  other.version = 1234;
  EXPECT_EQ(signWeights(testKey(), 77, 9, other), t);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
