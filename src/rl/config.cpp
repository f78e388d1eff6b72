#include "e2dc/rl/config.h"

#include <cmath>
#include <cstddef>
#include <sstream>

namespace e2dc {
namespace rl {

namespace {
template <class E>
EnumName named(E value, const char* name) {
  return {static_cast<int>(value), name};
}

template <class E>
bool parseNamed(const EnumNames& names, const std::string& name, E* out) {
  int value = 0;
  if (!parseEnumName(names, name, &value)) return false;
  *out = static_cast<E>(value);
  return true;
}

template <class E>
std::string nameOf(const EnumNames& names, E value) {
  return enumNameOf(names, static_cast<int>(value));
}
}  // namespace

const EnumNames& variantNames() {
  static const EnumNames names = {
      named(Variant::kSac, "sac"), named(Variant::kIqn, "iqn"), named(Variant::kIqnMtv, "iqn_mtv"),
      named(Variant::kIqnUcb, "iqn_ucb"), named(Variant::kE2dc, "e2dc")};
  return names;
}
const EnumNames& fractionsNames() {
  static const EnumNames names = {named(Fractions::kFixed, "fixed"),
                                  named(Fractions::kSampled, "sampled")};
  return names;
}
const EnumNames& temperatureLossNames() {
  static const EnumNames names = {named(TemperatureLoss::kDsac, "dsac"),
                                  named(TemperatureLoss::kSac, "sac")};
  return names;
}
const EnumNames& precisionNames() {
  static const EnumNames names = {named(nn::Precision::kFloat, "float"),
                                  named(nn::Precision::kBfloat16, "bfloat16")};
  return names;
}
const EnumNames& selectionNames() {
  static const EnumNames names = {named(Selection::kSample, "sample"),
                                  named(Selection::kUcb, "ucb"), named(Selection::kMean, "mean"),
                                  named(Selection::kCvar, "cvar")};
  return names;
}

bool parseVariant(const std::string& name, Variant* out) {
  return parseNamed(variantNames(), name, out);
}
std::string variantName(Variant v) {
  return nameOf(variantNames(), v);
}
bool parseFractions(const std::string& name, Fractions* out) {
  return parseNamed(fractionsNames(), name, out);
}
std::string fractionsName(Fractions f) {
  return nameOf(fractionsNames(), f);
}
bool parseTemperatureLoss(const std::string& name, TemperatureLoss* out) {
  return parseNamed(temperatureLossNames(), name, out);
}
std::string temperatureLossName(TemperatureLoss t) {
  return nameOf(temperatureLossNames(), t);
}
bool parsePrecision(const std::string& name, nn::Precision* out) {
  return parseNamed(precisionNames(), name, out);
}
std::string precisionName(nn::Precision p) {
  return nameOf(precisionNames(), p);
}
bool parseSelection(const std::string& name, Selection* out) {
  return parseNamed(selectionNames(), name, out);
}
std::string selectionName(Selection s) {
  return nameOf(selectionNames(), s);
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
  if (actor)
    actor->selection =
        v == Variant::kIqnUcb || v == Variant::kE2dc ? Selection::kUcb : Selection::kSample;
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
  if (c.threads < 0) return fail(error, bad("threads", c.threads, "must be >= 1 (or 0/auto)"));
  return true;
}

bool validate(const ActorConfig& c, std::string* error) {
  if (c.candidates < 1) return fail(error, bad("ucb_candidates", c.candidates, "must be >= 1"));
  if (!std::isfinite(c.lambda)) return fail(error, bad("ucb_lambda", c.lambda, "must be finite"));
  if (!(c.riskLevel > 0 && c.riskLevel <= 1))
    return fail(error, bad("risk_level", c.riskLevel, "must be in (0, 1]"));
  if (c.numQuantiles < 1)
    return fail(error, bad("summary_quantiles", c.numQuantiles, "must be >= 1"));
  return true;
}

bool needsQuantiles(const ActorConfig& c) {
  return c.selection == Selection::kUcb || c.selection == Selection::kCvar;
}

bool validate(const LearnerConfig& learner, const ActorConfig& actor, std::string* error) {
  if (!validate(learner, error) || !validate(actor, error)) return false;
  if (needsQuantiles(actor) && !isDistributional(learner.variant))
    return fail(error, "selection " + selectionName(actor.selection) +
                           " needs a quantile critic; variant " + variantName(learner.variant) +
                           " has none (use selection: mean or sample)");
  return true;
}

}  // namespace rl
}  // namespace e2dc
