// Tests of the transition's core forms (train/transition.h): the MAC is deterministic, covers every
// field of the view and is labelled apart from a weight push; the learner's rule for dropping a
// transition on arrival (oversized) with the bytes it would queue.
#include "e2dc/train/transition.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "e2dc/rl/signing.h"

namespace e2dc {
namespace train {
namespace {

struct Data {
  std::string agent = "/actor_0";
  std::vector<float> obs{0.1f, 0.2f}, action{0.5f}, next{0.3f, 0.4f};
  TransitionView view() const {
    TransitionView t;
    t.agent = &agent;
    t.seq = 7;
    t.episode = 2;
    t.step = 9;
    t.obs = obs.data();
    t.obsSize = obs.size();
    t.action = action.data();
    t.actionSize = action.size();
    t.reward = 1.5;
    t.nextObs = next.data();
    t.nextObsSize = next.size();
    t.terminal = false;
    t.truncated = true;
    t.policyVersion = 40;
    t.stampNs = 123456789;
    return t;
  }
};

Key testKey(uint8_t fill = 9) {
  return Key{std::vector<uint8_t>(32, fill)};
}

Tag sign(const TransitionView& t) {
  return signTransition(testKey(), t);
}

TEST(Transition, TheMacIsDeterministicAndVerifiable) {
  Data d;
  const Tag t = sign(d.view());
  EXPECT_EQ(t, sign(d.view()));
  // A kept signer gives the same tags, message after message.
  Hmac mac(testKey());
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(tagMatches(t, signTransition(&mac, d.view()).data(), 32));
  Data copy;  // the same values elsewhere in memory
  EXPECT_EQ(sign(copy.view()), t);
  EXPECT_NE(signTransition(testKey(0x11), d.view()), t) << "key";
}

// Every field a transition carries changes its MAC: none is left out of signTransition.
TEST(Transition, TheMacCoversEveryField) {
  Data d;
  const Tag base = sign(d.view());
  std::vector<float> other{9.f, 9.f};
  const std::string otherAgent = "/actor_1";
  const std::vector<std::pair<const char*, std::function<void(TransitionView*)>>> changes = {
      {"agent", [&](TransitionView* t) { t->agent = &otherAgent; }},
      {"seq", [](TransitionView* t) { ++t->seq; }},
      {"episode", [](TransitionView* t) { ++t->episode; }},
      {"step", [](TransitionView* t) { ++t->step; }},
      {"obs", [&](TransitionView* t) { t->obs = other.data(); }},
      {"obs size", [](TransitionView* t) { --t->obsSize; }},
      {"action", [&](TransitionView* t) { t->action = other.data(); }},
      {"reward", [](TransitionView* t) { t->reward += 1; }},
      {"next obs", [&](TransitionView* t) { t->nextObs = other.data(); }},
      {"terminal", [](TransitionView* t) { t->terminal = true; }},
      {"truncated", [](TransitionView* t) { t->truncated = false; }},
      {"policy version", [](TransitionView* t) { ++t->policyVersion; }},
      {"stamp", [](TransitionView* t) { ++t->stampNs; }},
  };
  for (const auto& c : changes) {
    TransitionView t = d.view();
    c.second(&t);
    EXPECT_NE(sign(t), base) << c.first;
  }
  // The same floats split differently between the arrays; a value inside each array; one bit of
  // the reward as the message's float32; the agent's text.
  TransitionView split = d.view();
  std::vector<float> joined{0.1f, 0.2f, 0.5f};
  split.obs = joined.data();
  split.action = joined.data() + 2;
  EXPECT_EQ(sign(split), base) << "the same values, elsewhere";
  split.obsSize = 3;
  split.actionSize = 0;
  EXPECT_NE(sign(split), base) << "obs/action boundary";
  for (std::vector<float>* v : {&d.obs, &d.action, &d.next}) {
    const float old = (*v)[0];
    (*v)[0] = old + 1;
    EXPECT_NE(sign(d.view()), base);
    (*v)[0] = old;
  }
  TransitionView reward = d.view();
  reward.reward = std::nextafter(1.5f, 2.0f);
  EXPECT_NE(sign(reward), base) << "reward";
  d.agent[1] = 'b';
  EXPECT_NE(sign(d.view()), base) << "agent text";
  d.agent[1] = 'a';
  // The arrival time and the MAC itself are not signed.
  TransitionView t = d.view();
  t.now = 99;
  EXPECT_EQ(sign(t), base);
}

// The two authenticated messages are labelled: an empty transition and an empty push differ.
TEST(Transition, TheMacIsLabelledApartFromAWeightPush) {
  const TransitionView empty;
  EXPECT_NE(signTransition(testKey(), empty), rl::signWeights(testKey(), 0, 0, {}));
}

// A hopper transition's sizes (obs 11, act 3) with an 8-byte name and a 32-byte MAC.
TransitionSizes hopper() {
  TransitionSizes s;
  s.obs = s.nextObs = 11;
  s.action = 3;
  s.agent = 8;
  s.mac = 32;
  return s;
}

TEST(Transition, OnlyFarTooLargeTransitionsAreDroppedOnArrival) {
  const TransitionSizes s = hopper();
  EXPECT_FALSE(oversized(s, 11, 3));
  TransitionSizes wrong = s;
  wrong.obs = 12;  // a slightly wrong size is the loop's to refuse, with its reason
  EXPECT_FALSE(oversized(wrong, 11, 3));
  wrong.obs = 2 * 11 + 64;
  EXPECT_FALSE(oversized(wrong, 11, 3));
  wrong.obs = 2 * 11 + 65;
  EXPECT_TRUE(oversized(wrong, 11, 3));
  const std::vector<std::pair<const char*, std::function<void(TransitionSizes*)>>> large = {
      {"next obs", [](TransitionSizes* x) { x->nextObs = 1 << 20; }},
      {"action", [](TransitionSizes* x) { x->action = 2 * 3 + 65; }},
      {"agent", [](TransitionSizes* x) { x->agent = 4097; }},
      {"mac", [](TransitionSizes* x) { x->mac = 65; }},
  };
  for (const auto& l : large) {
    TransitionSizes x = s;
    l.second(&x);
    EXPECT_TRUE(oversized(x, 11, 3)) << l.first;
  }
  TransitionSizes edge = s;
  edge.agent = 4096;
  edge.mac = 64;
  EXPECT_FALSE(oversized(edge, 11, 3));
}

TEST(Transition, QueuedBytesCountTheArraysTheNameAndTheMac) {
  EXPECT_EQ(queuedBytes(hopper(), 100), 100u + 4u * 25u + 8u + 32u);
}

}  // namespace
}  // namespace train
}  // namespace e2dc
