// Tests of the transition's core forms (train/transition.h): the MAC covers every field of the
// view, and the learner's rule for dropping a transition on arrival (oversized) with the bytes it
// would queue.
#include "e2dc/train/transition.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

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

Tag sign(const TransitionView& t) {
  Key k;
  k.bytes.assign(32, 9);
  return rl::signTransition(k, signedFields(t));
}

// Every field a transition carries changes its MAC: none is left out of signedFields.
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
  // The arrival time and the MAC itself are not signed.
  TransitionView t = d.view();
  t.now = 99;
  EXPECT_EQ(sign(t), base);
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
