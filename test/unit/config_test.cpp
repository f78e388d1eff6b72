// Tests of the learner's and actor's configuration: every enum value has one name that parses back
// to it, each variant fixes what the paper's variant fixes and nothing else, and validate() names
// the first bad field.
#include "e2dc/rl/config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

namespace e2dc {
namespace rl {
namespace {

// Every value of an enum (0 .. last) has exactly one name, parse and name agree, and an unknown
// name is refused without touching the output.
template <class E>
void expectNamesRoundTrip(const EnumNames& names, E last, bool (*parse)(const std::string&, E*),
                          std::string (*nameOf)(E)) {
  const int count = static_cast<int>(last) + 1;
  ASSERT_EQ(static_cast<int>(names.size()), count);
  std::set<std::string> seen;
  for (int v = 0; v < count; ++v) {
    const E value = static_cast<E>(v);
    const std::string name = nameOf(value);
    EXPECT_NE(name, "?") << v;
    EXPECT_TRUE(seen.insert(name).second) << name;
    E parsed = static_cast<E>(count - 1 - v);
    ASSERT_TRUE(parse(name, &parsed)) << name;
    EXPECT_EQ(parsed, value) << name;
  }
  E untouched = last;
  EXPECT_FALSE(parse("no such name", &untouched));
  EXPECT_EQ(untouched, last);
}

TEST(Config, EveryEnumValueHasOneName) {
  expectNamesRoundTrip(variantNames(), Variant::kE2dc, parseVariant, variantName);
  expectNamesRoundTrip(fractionsNames(), Fractions::kSampled, parseFractions, fractionsName);
  expectNamesRoundTrip(temperatureLossNames(), TemperatureLoss::kSac, parseTemperatureLoss,
                       temperatureLossName);
  expectNamesRoundTrip(precisionNames(), nn::Precision::kBfloat16, parsePrecision, precisionName);
  expectNamesRoundTrip(selectionNames(), Selection::kCvar, parseSelection, selectionName);
  EXPECT_EQ(enumNamesText(variantNames()), "sac | iqn | iqn_mtv | iqn_ucb | e2dc");
  EXPECT_EQ(variantName(static_cast<Variant>(99)), "?");
}

// What each variant fixes (the paper's Section 5 and its Table 1 rows), and that it leaves the
// other fields as they were.
TEST(Config, EachVariantFixesItsOwnFields) {
  struct Expected {
    Variant v;
    int m, k;
    bool targetPolicy;
    TemperatureLoss loss;
    Selection selection;
  };
  const Expected expected[] = {
      {Variant::kSac, 1, 1, false, TemperatureLoss::kSac, Selection::kSample},
      {Variant::kIqn, 64, 1, true, TemperatureLoss::kDsac, Selection::kSample},
      {Variant::kIqnMtv, 8, 8, true, TemperatureLoss::kDsac, Selection::kSample},
      {Variant::kIqnUcb, 64, 1, true, TemperatureLoss::kDsac, Selection::kUcb},
      {Variant::kE2dc, 8, 8, true, TemperatureLoss::kDsac, Selection::kUcb},
  };
  for (const Expected& e : expected) {
    SCOPED_TRACE(variantName(e.v));
    LearnerConfig learner;
    learner.hidden = 17;
    learner.numQuantiles = 5;
    ActorConfig actor;
    actor.selection = Selection::kCvar;
    actor.candidates = 3;
    applyVariant(e.v, &learner, &actor);
    EXPECT_EQ(learner.variant, e.v);
    EXPECT_EQ(learner.targetQuantiles, e.m);
    EXPECT_EQ(learner.targetActions, e.k);
    EXPECT_EQ(learner.targetPolicy, e.targetPolicy);
    EXPECT_EQ(learner.temperatureLoss, e.loss);
    EXPECT_EQ(actor.selection, e.selection);
    EXPECT_EQ(learner.hidden, 17);  // untouched
    EXPECT_EQ(learner.numQuantiles, 5);
    EXPECT_EQ(actor.candidates, 3);
    EXPECT_EQ(isDistributional(e.v), e.v != Variant::kSac);
    applyVariant(e.v, nullptr, nullptr);  // either side may be left out
  }
}

LearnerConfig valid() {
  LearnerConfig c;
  c.obsDim = 4;
  c.actDim = 1;
  return c;
}

std::string learnerRefusal(void (*edit)(LearnerConfig*)) {
  LearnerConfig c = valid();
  edit(&c);
  std::string error;
  EXPECT_FALSE(validate(c, &error));
  return error;
}

std::string actorRefusal(void (*edit)(ActorConfig*)) {
  ActorConfig c;
  edit(&c);
  std::string error;
  EXPECT_FALSE(validate(c, &error));
  return error;
}

TEST(Config, ValidateNamesTheFirstBadField) {
  std::string error;
  EXPECT_TRUE(validate(valid(), &error)) << error;
  EXPECT_TRUE(validate(ActorConfig(), &error)) << error;
  EXPECT_EQ(learnerRefusal([](LearnerConfig* c) { c->obsDim = 0; }),
            "obs_dim = 0 is invalid: must be > 0");
  EXPECT_EQ(learnerRefusal([](LearnerConfig* c) { c->actDim = -2; }),
            "act_dim = -2 is invalid: must be > 0");
  EXPECT_EQ(learnerRefusal([](LearnerConfig* c) { c->batchSize = 0; }),
            "batch_size = 0 is invalid: must be > 0");
  EXPECT_EQ(learnerRefusal([](LearnerConfig* c) { c->variant = Variant::kSac; }),
            "target_quantiles = 8 is invalid: must be 1 for variant sac");
  EXPECT_EQ(learnerRefusal([](LearnerConfig* c) { c->threads = -1; }),
            "threads = -1 is invalid: must be >= 1 (or 0/auto)");
  EXPECT_EQ(actorRefusal([](ActorConfig* c) { c->candidates = 0; }),
            "ucb_candidates = 0 is invalid: must be >= 1");
  EXPECT_NE(actorRefusal([](ActorConfig* c) { c->lambda = INFINITY; }).find("must be finite"),
            std::string::npos);
  EXPECT_EQ(actorRefusal([](ActorConfig* c) { c->riskLevel = 0; }),
            "risk_level = 0 is invalid: must be in (0, 1]");
  EXPECT_EQ(actorRefusal([](ActorConfig* c) { c->numQuantiles = 0; }),
            "summary_quantiles = 0 is invalid: must be >= 1");
}

// ucb and cvar score quantiles: they need a distributional critic; mean and sample do not.
TEST(Config, ScoringByQuantilesNeedsAQuantileCritic) {
  LearnerConfig sac = valid();
  ActorConfig actor;
  applyVariant(Variant::kSac, &sac, &actor);
  std::string error;
  for (Selection s : {Selection::kSample, Selection::kMean}) {
    actor.selection = s;
    EXPECT_FALSE(needsQuantiles(actor));
    EXPECT_TRUE(validate(sac, actor, &error)) << error;
  }
  for (Selection s : {Selection::kUcb, Selection::kCvar}) {
    actor.selection = s;
    EXPECT_TRUE(needsQuantiles(actor));
    EXPECT_TRUE(scoresCandidates(s));
    EXPECT_FALSE(validate(sac, actor, &error));
    EXPECT_EQ(error, "selection " + selectionName(s) +
                         " needs a quantile critic; variant sac has none (use selection: mean or "
                         "sample)");
  }
  EXPECT_FALSE(scoresCandidates(Selection::kSample));
}

TEST(Config, TargetEntropyDefaultsToMinusTheActionSize) {
  LearnerConfig c = valid();
  c.actDim = 6;
  EXPECT_EQ(targetEntropyOf(c), -6.0);
  c.targetEntropy = -1.5;
  EXPECT_EQ(targetEntropyOf(c), -1.5);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
