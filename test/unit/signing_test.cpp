// Tests of the weight-push and transition tags: deterministic, verifiable with the constant-time
// comparison, and changed by a change to any single field.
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

struct TransitionData {
  std::string agent = "agent_0";
  std::vector<float> obs = {0.1f, 0.2f, 0.3f};
  std::vector<float> action = {-0.5f};
  std::vector<float> next = {0.4f, 0.5f, 0.6f};
  TransitionFields fields() const {
    TransitionFields f;
    f.agent = agent.data();
    f.agentSize = agent.size();
    f.seq = 41;
    f.episode = 3;
    f.step = 17;
    f.observation = obs.data();
    f.observationSize = obs.size();
    f.action = action.data();
    f.actionSize = action.size();
    f.reward = 1.25f;
    f.nextObservation = next.data();
    f.nextObservationSize = next.size();
    f.terminal = false;
    f.truncated = true;
    f.policyVersion = 1000;
    f.stampNs = 1700000000123456789ull;
    return f;
  }
};

TEST(SignTransition, DeterministicAndVerifiable) {
  TransitionData d;
  const Tag t = signTransition(testKey(), d.fields());
  EXPECT_EQ(t, signTransition(testKey(), d.fields()));
  Hmac mac(testKey());
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(tagMatches(t, signTransition(&mac, d.fields()).data(), 32));
  TransitionData copy;  // the same values elsewhere in memory
  EXPECT_EQ(signTransition(testKey(), copy.fields()), t);
}

TEST(SignTransition, EverySingleFieldChangesTheTag) {
  TransitionData d;
  const Tag t = signTransition(testKey(), d.fields());
  std::vector<std::pair<std::string, std::function<void(TransitionFields*)>>> edits = {
      {"agent", [](TransitionFields* f) { f->agentSize -= 1; }},
      {"seq", [](TransitionFields* f) { f->seq += 1; }},
      {"episode", [](TransitionFields* f) { f->episode += 1; }},
      {"step", [](TransitionFields* f) { f->step += 1; }},
      {"observation size", [](TransitionFields* f) { f->observationSize -= 1; }},
      {"action size", [](TransitionFields* f) { f->actionSize = 0; }},
      {"next observation size", [](TransitionFields* f) { f->nextObservationSize -= 1; }},
      {"reward", [](TransitionFields* f) { f->reward = std::nextafter(f->reward, 2.0f); }},
      {"terminal", [](TransitionFields* f) { f->terminal = !f->terminal; }},
      {"truncated", [](TransitionFields* f) { f->truncated = !f->truncated; }},
      {"policy version", [](TransitionFields* f) { f->policyVersion += 1; }},
      {"stamp", [](TransitionFields* f) { f->stampNs += 1; }},
      // The same floats split differently between the arrays.
      {"obs/action boundary",
       [](TransitionFields* f) {
         f->observationSize = 2;
         f->action = f->observation + 2;
         f->actionSize = 1;
       }},
  };
  for (auto& e : edits) {
    TransitionFields f = d.fields();
    e.second(&f);
    EXPECT_NE(signTransition(testKey(), f), t) << e.first;
  }
  // A value inside each array.
  for (std::vector<float>* v : {&d.obs, &d.action, &d.next}) {
    const float old = (*v)[0];
    (*v)[0] = old + 1;
    EXPECT_NE(signTransition(testKey(), d.fields()), t);
    (*v)[0] = old;
  }
  d.agent[0] = 'b';
  EXPECT_NE(signTransition(testKey(), d.fields()), t) << "agent text";
  EXPECT_NE(signTransition(testKey(0x11), TransitionData().fields()), t) << "key";
}

// The two kinds are labelled: an empty transition and an empty weight push differ.
TEST(Signing, KindsAreSeparated) {
  const TransitionFields empty;
  const WeightSnapshot none;
  EXPECT_NE(signTransition(testKey(), empty), signWeights(testKey(), 0, 0, none));
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
