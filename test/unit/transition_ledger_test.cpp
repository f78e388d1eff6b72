// Tests of the transition ledger: the seqs lost in a learner restart counted once per agent and
// resume, across several restarts, and what cannot be counted said so.
#include "e2dc/train/transition_ledger.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace e2dc {
namespace train {
namespace {

// A learner resumed from a checkpoint whose ledger is `saved`.
TransitionLedger resumedFrom(const std::vector<char>& saved) {
  TransitionLedger l;
  std::string error;
  EXPECT_TRUE(l.resume(saved, &error)) << error;
  return l;
}

TEST(TransitionLedger, CountsTheSeqsBetweenTheSaveAndTheFirstTransitionAfterAResume) {
  TransitionLedger before;
  for (uint64_t seq = 1; seq <= 100; ++seq) before.accepted("/a", seq);
  for (uint64_t seq = 1; seq <= 40; ++seq) before.accepted("/b", seq);
  const std::vector<char> saved = before.encode();
  before.accepted("/a", 101);  // after the save: lost with the learner
  EXPECT_EQ(before.lost(), 0);

  TransitionLedger after = resumedFrom(saved);
  EXPECT_TRUE(after.counted());
  EXPECT_EQ(after.resumes(), 1);
  EXPECT_EQ(after.awaited(), 2u);
  EXPECT_EQ(after.accepted("/a", 131), 30);  // 101..130 never reached the replay
  EXPECT_EQ(after.lost(), 30);
  EXPECT_EQ(after.accepted("/a", 132), 0);  // counted once
  after.accepted("/b", 41);                 // nothing lost
  after.accepted("/c", 7);                  // a new agent: nothing known, nothing counted
  EXPECT_EQ(after.lost(), 30);
  EXPECT_EQ(after.awaited(), 0u);
  EXPECT_EQ(after.agents(), 3u);
}

TEST(TransitionLedger, TotalsCarryOverAndASecondCrashBeforeASaveCountsFromTheSameSave) {
  TransitionLedger first;
  first.accepted("/a", 10);
  const std::vector<char> save1 = first.encode();
  TransitionLedger second = resumedFrom(save1);
  second.accepted("/a", 15);  // 11..14 lost
  const std::vector<char> save2 = second.encode();
  second.accepted("/a", 20);
  // A crash now resumes from save2 (lost 4, one resume): 16..24 are lost next.
  TransitionLedger third = resumedFrom(save2);
  third.accepted("/a", 25);
  EXPECT_EQ(third.lost(), 4 + 9);
  EXPECT_EQ(third.resumes(), 2);
  // Had it crashed before save2, the resume from save1 would count 11..24 at once.
  TransitionLedger again = resumedFrom(save1);
  again.accepted("/a", 25);
  EXPECT_EQ(again.lost(), 14);
}

TEST(TransitionLedger, AnAgentNotHeardSinceTheResumeKeepsItsSeqInTheNextSave) {
  TransitionLedger a;
  a.accepted("/a", 10);
  a.accepted("/b", 20);
  TransitionLedger b = resumedFrom(a.encode());
  b.accepted("/a", 11);
  TransitionLedger c = resumedFrom(b.encode());
  c.accepted("/b", 25);
  EXPECT_EQ(c.lost(), 4);
}

TEST(TransitionLedger, SeqsThatGoBackAndForgottenAgentsCountNothing) {
  TransitionLedger a;
  a.accepted("/a", 50);
  a.accepted("/b", 50);
  TransitionLedger b = resumedFrom(a.encode());
  b.accepted("/a", 3);  // restarted too: its numbering began again
  b.forget("/b");
  b.accepted("/b", 90);
  EXPECT_EQ(b.lost(), 0);
}

TEST(TransitionLedger, ABlockWithoutALedgerCountsNothingAndACorruptOneIsRefused) {
  TransitionLedger l;
  std::string error;
  ASSERT_TRUE(l.resume({}, &error)) << error;
  EXPECT_FALSE(l.counted());
  EXPECT_EQ(l.resumes(), 1);
  ASSERT_TRUE(l.resume({'T', 'R', 'N', 'R', 1, 2, 3}, &error)) << error;  // e2dc_train's block
  EXPECT_FALSE(l.counted());
  TransitionLedger good;
  good.accepted("/a", 5);
  std::vector<char> bad = good.encode();
  bad.pop_back();
  TransitionLedger m;
  m.accepted("/x", 1);
  EXPECT_FALSE(m.resume(bad, &error));
  EXPECT_NE(error.find("transition ledger is corrupt"), std::string::npos) << error;
  EXPECT_EQ(m.agents(), 1u);
  EXPECT_EQ(m.resumes(), 0);
  bad = good.encode();
  bad.push_back(0);
  EXPECT_FALSE(m.resume(bad, &error));
}

}  // namespace
}  // namespace train
}  // namespace e2dc
