#include "e2dc/rl/config.h"

#include <cmath>
#include <sstream>

namespace e2dc {
namespace rl {

namespace {
struct VariantName {
  Variant v;
  const char* name;
};
const VariantName kVariants[] = {{Variant::kSac, "sac"},
                                 {Variant::kIqn, "iqn"},
                                 {Variant::kIqnMtv, "iqn_mtv"},
                                 {Variant::kIqnUcb, "iqn_ucb"},
                                 {Variant::kE2dc, "e2dc"}};
}  // namespace

bool parseVariant(const std::string& name, Variant* out) {
  for (const auto& vn : kVariants) {
    if (name == vn.name) {
      *out = vn.v;
      return true;
    }
  }
  return false;
}

std::string variantName(Variant v) {
  for (const auto& vn : kVariants)
    if (vn.v == v) return vn.name;
  return "?";
}

bool parseFractionType(const std::string& name, FractionType* out) {
  if (name == "iqn")
    *out = FractionType::kIqn;
  else if (name == "fix")
    *out = FractionType::kFix;
  else
    return false;
  return true;
}

std::string fractionTypeName(FractionType f) {
  return f == FractionType::kIqn ? "iqn" : "fix";
}

bool parseTemperatureLoss(const std::string& name, TemperatureLoss* out) {
  if (name == "dsac")
    *out = TemperatureLoss::kDsac;
  else if (name == "sac")
    *out = TemperatureLoss::kSac;
  else
    return false;
  return true;
}

std::string temperatureLossName(TemperatureLoss t) {
  return t == TemperatureLoss::kDsac ? "dsac" : "sac";
}

bool parseUcbFractions(const std::string& name, UcbFractions* out) {
  if (name == "fixed")
    *out = UcbFractions::kFixed;
  else if (name == "sampled")
    *out = UcbFractions::kSampled;
  else
    return false;
  return true;
}

std::string ucbFractionsName(UcbFractions f) {
  return f == UcbFractions::kFixed ? "fixed" : "sampled";
}

bool parsePrecision(const std::string& name, nn::Precision* out) {
  if (name == "float")
    *out = nn::Precision::kFloat;
  else if (name == "bfloat16")
    *out = nn::Precision::kBfloat16;
  else
    return false;
  return true;
}

std::string precisionName(nn::Precision p) {
  return p == nn::Precision::kFloat ? "float" : "bfloat16";
}

void applyVariant(Variant v, LearnerConfig* learner, ActorConfig* actor) {
  if (learner) {
    learner->variant = v;
    switch (v) {
      case Variant::kSac:
        learner->targetQuantiles = 1;
        learner->targetActions = 1;
        learner->targetPolicy = false;
        learner->temperatureLoss = TemperatureLoss::kSac;
        break;
      case Variant::kIqn:
      case Variant::kIqnUcb:
        learner->targetQuantiles = 64;
        learner->targetActions = 1;
        learner->targetPolicy = true;
        learner->temperatureLoss = TemperatureLoss::kDsac;
        break;
      case Variant::kIqnMtv:
      case Variant::kE2dc:
        learner->targetQuantiles = 8;
        learner->targetActions = 8;
        learner->targetPolicy = true;
        learner->temperatureLoss = TemperatureLoss::kDsac;
        break;
    }
  }
  if (actor) actor->ucb = (v == Variant::kIqnUcb || v == Variant::kE2dc);
}

double targetEntropyOf(const LearnerConfig& c) {
  return std::isnan(c.targetEntropy) ? -static_cast<double>(c.actDim) : c.targetEntropy;
}

static bool fail(std::string* error, const std::string& what) {
  if (error) *error = what;
  return false;
}

template <class V>
static std::string bad(const char* key, V value, const char* need) {
  std::ostringstream s;
  s << key << " = " << value << " is invalid: " << need;
  return s.str();
}

bool validate(const LearnerConfig& c, std::string* error) {
  if (c.obsDim <= 0) return fail(error, bad("obs_dim", c.obsDim, "must be > 0"));
  if (c.actDim <= 0) return fail(error, bad("act_dim", c.actDim, "must be > 0"));
  if (c.hidden <= 0) return fail(error, bad("hidden", c.hidden, "must be > 0"));
  if (c.embedDim <= 0) return fail(error, bad("embed_dim", c.embedDim, "must be > 0"));
  if (c.batchSize <= 0) return fail(error, bad("batch_size", c.batchSize, "must be > 0"));
  if (c.numQuantiles <= 0) return fail(error, bad("num_quantiles", c.numQuantiles, "must be > 0"));
  if (c.targetQuantiles <= 0)
    return fail(error, bad("target_quantiles", c.targetQuantiles, "must be > 0"));
  if (c.targetActions <= 0)
    return fail(error, bad("target_actions", c.targetActions, "must be > 0"));
  if (c.variant == Variant::kSac && c.targetQuantiles != 1)
    return fail(error, bad("target_quantiles", c.targetQuantiles, "must be 1 for variant sac"));
  if (!(c.gamma >= 0 && c.gamma <= 1))
    return fail(error, bad("gamma", c.gamma, "must be in [0, 1]"));
  if (!(c.softTau > 0 && c.softTau <= 1))
    return fail(error, bad("soft_tau", c.softTau, "must be in (0, 1]"));
  if (!(c.policyLr > 0)) return fail(error, bad("policy_lr", c.policyLr, "must be > 0"));
  if (!(c.criticLr > 0)) return fail(error, bad("critic_lr", c.criticLr, "must be > 0"));
  if (!(c.alphaLr > 0)) return fail(error, bad("alpha_lr", c.alphaLr, "must be > 0"));
  if (!(c.alpha > 0) || !std::isfinite(c.alpha))
    return fail(error, bad("alpha", c.alpha, "must be finite and > 0"));
  if (!(c.initialAlpha > 0) || !std::isfinite(c.initialAlpha))
    return fail(error, bad("initial_alpha", c.initialAlpha, "must be finite and > 0"));
  if (!std::isnan(c.targetEntropy) && !std::isfinite(c.targetEntropy))
    return fail(error, bad("target_entropy", c.targetEntropy, "must be finite (or unset)"));
  if (!(c.huberKappa > 0)) return fail(error, bad("huber_kappa", c.huberKappa, "must be > 0"));
  if (c.threads < 0) return fail(error, bad("threads", c.threads, "must be >= 1 (or 0/auto)"));
  return true;
}

bool validate(const ActorConfig& c, std::string* error) {
  if (c.candidates < 1) return fail(error, bad("ucb_candidates", c.candidates, "must be >= 1"));
  if (!std::isfinite(c.lambda)) return fail(error, bad("ucb_lambda", c.lambda, "must be finite"));
  if (c.numQuantiles < 1)
    return fail(error, bad("summary_quantiles", c.numQuantiles, "must be >= 1"));
  return true;
}

}  // namespace rl
}  // namespace e2dc
