// Tests of settings by name (setOption, listOptions) and of configuration validation.
#include "e2dc/rl/options.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace e2dc {
namespace rl {
namespace {

void set(const std::string& key, const std::string& value, LearnerConfig* l, ActorConfig* a) {
  std::string error;
  bool known = false;
  EXPECT_TRUE(setOption(key, value, l, a, &error, &known)) << key << ": " << error;
  EXPECT_TRUE(known) << key;
}

TEST(SetOption, VariantAppliesItsDefaults) {
  LearnerConfig l;
  ActorConfig a;
  // Start far from every variant's values.
  l.targetQuantiles = 3;
  l.targetActions = 3;
  l.targetPolicy = false;
  a.ucb = false;

  l.temperatureLoss = TemperatureLoss::kSac;
  set("variant", "e2dc", &l, &a);
  EXPECT_EQ(l.variant, Variant::kE2dc);
  EXPECT_EQ(l.temperatureLoss, TemperatureLoss::kDsac);
  EXPECT_EQ(l.targetQuantiles, 8);
  EXPECT_EQ(l.targetActions, 8);
  EXPECT_TRUE(l.targetPolicy);
  EXPECT_TRUE(a.ucb);

  set("variant", "iqn", &l, &a);
  EXPECT_EQ(l.variant, Variant::kIqn);
  EXPECT_EQ(l.targetQuantiles, 64);
  EXPECT_EQ(l.targetActions, 1);
  EXPECT_TRUE(l.targetPolicy);
  EXPECT_FALSE(a.ucb);

  set("variant", "sac", &l, &a);
  EXPECT_EQ(l.variant, Variant::kSac);
  EXPECT_EQ(l.temperatureLoss, TemperatureLoss::kSac);
  EXPECT_EQ(l.targetQuantiles, 1);
  EXPECT_EQ(l.targetActions, 1);
  EXPECT_FALSE(l.targetPolicy);
  EXPECT_FALSE(a.ucb);

  set("variant", "iqn_mtv", &l, &a);
  EXPECT_EQ(l.variant, Variant::kIqnMtv);
  EXPECT_EQ(l.temperatureLoss, TemperatureLoss::kDsac);
  EXPECT_EQ(l.targetQuantiles, 8);
  EXPECT_EQ(l.targetActions, 8);
  EXPECT_TRUE(l.targetPolicy);
  EXPECT_FALSE(a.ucb);

  set("variant", "iqn_ucb", &l, &a);
  EXPECT_EQ(l.variant, Variant::kIqnUcb);
  EXPECT_EQ(l.targetQuantiles, 64);
  EXPECT_EQ(l.targetActions, 1);
  EXPECT_TRUE(l.targetPolicy);
  EXPECT_TRUE(a.ucb);
}

TEST(SetOption, LaterKeysOverrideTheVariant) {
  LearnerConfig l;
  ActorConfig a;
  set("variant", "e2dc", &l, &a);
  set("target_actions", "4", &l, &a);
  set("ucb", "false", &l, &a);
  EXPECT_EQ(l.targetActions, 4);
  EXPECT_EQ(l.targetQuantiles, 8);
  EXPECT_FALSE(a.ucb);
  // The other fields a variant does not fix are left alone.
  set("hidden", "32", &l, &a);
  set("variant", "iqn", &l, &a);
  EXPECT_EQ(l.hidden, 32);
}

TEST(SetOption, EveryKeySetsItsField) {
  struct Case {
    const char* key;
    const char* value;
    std::function<bool(const LearnerConfig&, const ActorConfig&)> check;
  };
  const std::vector<Case> cases = {
      {"hidden", "32", [](auto& l, auto&) { return l.hidden == 32; }},
      {"embed_dim", "16", [](auto& l, auto&) { return l.embedDim == 16; }},
      {"batch_size", "128", [](auto& l, auto&) { return l.batchSize == 128; }},
      {"num_quantiles", "32", [](auto& l, auto&) { return l.numQuantiles == 32; }},
      {"target_quantiles", "5", [](auto& l, auto&) { return l.targetQuantiles == 5; }},
      {"target_actions", "6", [](auto& l, auto&) { return l.targetActions == 6; }},
      {"fractions", "fix", [](auto& l, auto&) { return l.fractions == FractionType::kFix; }},
      {"gamma", "0.95", [](auto& l, auto&) { return l.gamma == 0.95; }},
      {"soft_tau", "0.01", [](auto& l, auto&) { return l.softTau == 0.01; }},
      {"policy_lr", "1e-4", [](auto& l, auto&) { return l.policyLr == 1e-4; }},
      {"critic_lr", "2e-4", [](auto& l, auto&) { return l.criticLr == 2e-4; }},
      {"alpha_lr", "5e-4", [](auto& l, auto&) { return l.alphaLr == 5e-4; }},
      {"auto_alpha", "false", [](auto& l, auto&) { return !l.autoAlpha; }},
      {"alpha", "0.05", [](auto& l, auto&) { return l.alpha == 0.05; }},
      {"initial_alpha", "0.3", [](auto& l, auto&) { return l.initialAlpha == 0.3; }},
      {"temperature_loss", "sac",
       [](auto& l, auto&) { return l.temperatureLoss == TemperatureLoss::kSac; }},
      {"target_entropy", "-3.5", [](auto& l, auto&) { return l.targetEntropy == -3.5; }},
      {"target_policy", "false", [](auto& l, auto&) { return !l.targetPolicy; }},
      {"huber_kappa", "2", [](auto& l, auto&) { return l.huberKappa == 2.0; }},
      {"threads", "4", [](auto& l, auto&) { return l.threads == 4; }},
      {"precision", "bfloat16",
       [](auto& l, auto&) { return l.precision == nn::Precision::kBfloat16; }},
      {"seed", "12345", [](auto& l, auto&) { return l.seed == 12345u; }},
      {"ucb", "false", [](auto&, auto& a) { return !a.ucb; }},
      {"ucb_candidates", "20", [](auto&, auto& a) { return a.candidates == 20; }},
      {"ucb_lambda", "10.5", [](auto&, auto& a) { return a.lambda == 10.5; }},
      {"summary_quantiles", "16", [](auto&, auto& a) { return a.numQuantiles == 16; }},
      {"ucb_fractions", "sampled",
       [](auto&, auto& a) { return a.fractions == UcbFractions::kSampled; }},
  };
  for (const Case& c : cases) {
    LearnerConfig l;
    ActorConfig a;
    EXPECT_FALSE(c.check(l, a)) << c.key << ": the default already has the test value";
    set(c.key, c.value, &l, &a);
    EXPECT_TRUE(c.check(l, a)) << c.key << " = " << c.value << " did not take";
  }
  // target_entropy "auto" means NaN (-act_dim at use).
  LearnerConfig l;
  ActorConfig a;
  set("target_entropy", "-1", &l, &a);
  set("target_entropy", "auto", &l, &a);
  EXPECT_TRUE(std::isnan(l.targetEntropy));
  l.actDim = 6;
  EXPECT_DOUBLE_EQ(targetEntropyOf(l), -6.0);
  set("fractions", "iqn", &l, &a);
  EXPECT_EQ(l.fractions, FractionType::kIqn);
  // threads "auto" (the default) is 0: the machine's cores at setThreads().
  EXPECT_EQ(LearnerConfig().threads, 0);
  set("threads", "3", &l, &a);
  set("threads", "auto", &l, &a);
  EXPECT_EQ(l.threads, 0);
}

TEST(SetOption, UnknownKeyIsNamedAndNotKnown) {
  LearnerConfig l;
  ActorConfig a;
  const LearnerConfig before = l;
  std::string error;
  bool known = true;
  EXPECT_FALSE(setOption("batchsize", "256", &l, &a, &error, &known));
  EXPECT_FALSE(known);
  EXPECT_NE(error.find("batchsize"), std::string::npos) << error;
  EXPECT_NE(error.find("unknown"), std::string::npos) << error;
  EXPECT_EQ(l.batchSize, before.batchSize);
  EXPECT_FALSE(setOption("", "1", &l, &a, nullptr, nullptr));  // null error/known are fine
}

TEST(SetOption, BadValueNamesTheKey) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"batch_size", "abc"},
      {"batch_size", "2.5"},
      {"hidden", ""},
      {"gamma", "x"},
      {"soft_tau", "0.1.2"},
      {"ucb", "maybe"},
      {"auto_alpha", "yes"},
      {"variant", "e2dcx"},
      {"fractions", "random"},
      {"seed", "one"},
      {"ucb_lambda", "big"},
      {"target_entropy", "a"},
      {"temperature_loss", "rlkit"},
      {"ucb_fractions", "random"},
      {"initial_alpha", "one"},
  };
  for (const auto& kv : bad) {
    LearnerConfig l;
    ActorConfig a;
    std::string error;
    bool known = false;
    EXPECT_FALSE(setOption(kv.first, kv.second, &l, &a, &error, &known))
        << kv.first << " = '" << kv.second << "' accepted";
    EXPECT_TRUE(known) << kv.first;
    EXPECT_NE(error.find(kv.first), std::string::npos) << "error '" << error << "' lacks the key";
    EXPECT_EQ(l.batchSize, LearnerConfig().batchSize);
    EXPECT_EQ(l.variant, LearnerConfig().variant);
  }
}

// Reveals bug: an integer setting outside int's range is accepted and silently wrapped, e.g.
// hidden = 4294967312 (2^32 + 16) becomes 16 and batch_size = 1e10 becomes 1410065408
// (src/rl/options.cpp:21-26, setInt casts long long to int without a range check).
TEST(SetOption, IntegerOutOfRangeIsRefused) {
  for (const char* key : {"hidden", "batch_size", "ucb_candidates"}) {
    for (const char* value : {"4294967312", "1e10", "-4294967295"}) {
      LearnerConfig l;
      ActorConfig a;
      std::string error;
      EXPECT_FALSE(setOption(key, value, &l, &a, &error)) << key << " = " << value << " accepted";
      EXPECT_EQ(l.hidden, LearnerConfig().hidden) << key << " = " << value;
      EXPECT_EQ(l.batchSize, LearnerConfig().batchSize) << key << " = " << value;
      EXPECT_EQ(a.candidates, ActorConfig().candidates) << key << " = " << value;
    }
  }
}

// listOptions prints every key with a value setOption takes back: copying a non-default
// configuration through its listing reproduces it.
TEST(ListOptions, RoundTripsThroughSetOption) {
  LearnerConfig l;
  ActorConfig a;
  set("variant", "iqn_mtv", &l, &a);
  set("hidden", "48", &l, &a);
  set("gamma", "0.97", &l, &a);
  set("target_entropy", "-2.5", &l, &a);
  set("fractions", "fix", &l, &a);
  set("seed", "77", &l, &a);
  set("ucb_lambda", "3.25", &l, &a);
  set("target_actions", "3", &l, &a);
  const auto listed = listOptions(l, a);
  EXPECT_GE(listed.size(), 24u);
  LearnerConfig l2;
  ActorConfig a2;
  for (const auto& kv : listed) set(kv.first, kv.second, &l2, &a2);
  EXPECT_EQ(listOptions(l2, a2), listed);
  EXPECT_EQ(l2.variant, Variant::kIqnMtv);
  EXPECT_EQ(l2.hidden, 48);
  EXPECT_EQ(l2.targetActions, 3);
  EXPECT_DOUBLE_EQ(l2.gamma, 0.97);
  EXPECT_EQ(l2.fractions, FractionType::kFix);
  // Each key appears once.
  for (size_t i = 0; i < listed.size(); ++i)
    for (size_t j = i + 1; j < listed.size(); ++j) EXPECT_NE(listed[i].first, listed[j].first);
}

LearnerConfig validLearner() {
  LearnerConfig c;
  c.obsDim = 4;
  c.actDim = 2;
  return c;
}

void expectInvalid(const LearnerConfig& c, const std::string& key) {
  std::string error;
  EXPECT_FALSE(validate(c, &error)) << key;
  EXPECT_NE(error.find(key), std::string::npos) << "error '" << error << "' lacks '" << key << "'";
}

TEST(Validate, DefaultsWithDimensionsAreValid) {
  std::string error;
  EXPECT_TRUE(validate(validLearner(), &error)) << error;
  EXPECT_TRUE(validate(ActorConfig(), &error)) << error;
  // Every variant's defaults are valid.
  for (Variant v :
       {Variant::kSac, Variant::kIqn, Variant::kIqnMtv, Variant::kIqnUcb, Variant::kE2dc}) {
    LearnerConfig c = validLearner();
    ActorConfig a;
    applyVariant(v, &c, &a);
    EXPECT_TRUE(validate(c, &error)) << variantName(v) << ": " << error;
    EXPECT_TRUE(validate(a, &error)) << variantName(v) << ": " << error;
  }
  // Bounds that are allowed.
  LearnerConfig c = validLearner();
  c.gamma = 1.0;
  c.softTau = 1.0;
  EXPECT_TRUE(validate(c, &error)) << error;
  c.gamma = 0.0;
  EXPECT_TRUE(validate(c, &error)) << error;
}

TEST(Validate, LearnerRejectsNamingTheKey) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* key;
    std::function<void(LearnerConfig*)> spoil;
  };
  const std::vector<Case> cases = {
      {"obs_dim", [](LearnerConfig* c) { c->obsDim = 0; }},
      {"act_dim", [](LearnerConfig* c) { c->actDim = -1; }},
      {"hidden", [](LearnerConfig* c) { c->hidden = 0; }},
      {"embed_dim", [](LearnerConfig* c) { c->embedDim = 0; }},
      {"batch_size", [](LearnerConfig* c) { c->batchSize = 0; }},
      {"batch_size", [](LearnerConfig* c) { c->batchSize = -5; }},
      {"num_quantiles", [](LearnerConfig* c) { c->numQuantiles = 0; }},
      {"target_quantiles", [](LearnerConfig* c) { c->targetQuantiles = 0; }},
      {"target_actions", [](LearnerConfig* c) { c->targetActions = 0; }},
      {"target_quantiles",
       [](LearnerConfig* c) {
         applyVariant(Variant::kSac, c, nullptr);
         c->targetQuantiles = 8;
       }},
      {"gamma", [](LearnerConfig* c) { c->gamma = 1.5; }},
      {"gamma", [](LearnerConfig* c) { c->gamma = -0.1; }},
      {"gamma", [nan](LearnerConfig* c) { c->gamma = nan; }},
      {"soft_tau", [](LearnerConfig* c) { c->softTau = 0; }},
      {"soft_tau", [](LearnerConfig* c) { c->softTau = 1.5; }},
      {"policy_lr", [](LearnerConfig* c) { c->policyLr = 0; }},
      {"critic_lr", [](LearnerConfig* c) { c->criticLr = -1e-3; }},
      {"alpha_lr", [nan](LearnerConfig* c) { c->alphaLr = nan; }},
      {"alpha", [](LearnerConfig* c) { c->alpha = 0; }},
      {"alpha", [inf](LearnerConfig* c) { c->alpha = inf; }},
      {"target_entropy", [inf](LearnerConfig* c) { c->targetEntropy = -inf; }},
      {"huber_kappa", [](LearnerConfig* c) { c->huberKappa = 0; }},
      {"threads", [](LearnerConfig* c) { c->threads = -1; }},
  };
  for (const Case& k : cases) {
    LearnerConfig c = validLearner();
    k.spoil(&c);
    expectInvalid(c, k.key);
  }
}

TEST(Validate, ActorRejectsNamingTheKey) {
  std::string error;
  ActorConfig a;
  a.candidates = 0;
  EXPECT_FALSE(validate(a, &error));
  EXPECT_NE(error.find("ucb_candidates"), std::string::npos) << error;
  a = ActorConfig();
  a.lambda = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(validate(a, &error));
  EXPECT_NE(error.find("ucb_lambda"), std::string::npos) << error;
  a = ActorConfig();
  a.numQuantiles = 0;
  EXPECT_FALSE(validate(a, &error));
  EXPECT_NE(error.find("summary_quantiles"), std::string::npos) << error;
}

// Setting a bad value by name passes setOption (it parses) and is caught by validate.
TEST(Validate, CatchesWhatSetOptionParses) {
  LearnerConfig c = validLearner();
  ActorConfig a;
  set("batch_size", "0", &c, &a);
  expectInvalid(c, "batch_size");
  c = validLearner();
  set("gamma", "1.5", &c, &a);
  expectInvalid(c, "gamma");
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
