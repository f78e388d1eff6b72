// Configuration of the learner and the actor as plain structs with the paper's defaults. The five
// variants of the paper come from one learner: applyVariant() sets what a variant fixes, and every
// field stays settable afterwards.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "e2dc/nn/matmul.h"
#include "e2dc/util/enum_names.h"

namespace e2dc {
namespace rl {

enum class Variant { kSac, kIqn, kIqnMtv, kIqnUcb, kE2dc };
// Quantile fractions: fixed midpoints (i + 0.5) / N, or drawn at random (the critic: IQN's random
// partitions per sample; the actor: N uniform draws per decision, the paper's samples
// Z^tau ~ Z(s, a)). One spelling for both keys, `fractions` and `ucb_fractions`: fixed | sampled.
enum class Fractions { kFixed, kSampled };
// Temperature objective: DSAC's -mean(alpha * (log pi + H)) (gradient -alpha * mean over log_alpha)
// or rlkit SAC's -mean(log_alpha * (log pi + H)) (gradient -mean).
enum class TemperatureLoss { kDsac, kSac };
// How an exploring decision chooses its action: one policy sample, or the best of L policy samples
// by a score: the paper's mean + lambda * std (ucb), the mean alone, or the CVaR (the mean of the
// lowest risk_level fraction of the quantiles: a risk-averse choice).
enum class Selection { kSample, kUcb, kMean, kCvar };
// Whether a selection compares L candidates (every one but sample).
inline bool scoresCandidates(Selection s) {
  return s != Selection::kSample;
}

// Each enum's names (util/enum_names.h), read by the functions below and the settings table.
const EnumNames& variantNames();
const EnumNames& fractionsNames();
const EnumNames& temperatureLossNames();
const EnumNames& precisionNames();
const EnumNames& selectionNames();

bool parseVariant(const std::string& name, Variant* out);
std::string variantName(Variant v);
bool parseFractions(const std::string& name, Fractions* out);  // fixed | sampled
std::string fractionsName(Fractions f);
bool parseTemperatureLoss(const std::string& name, TemperatureLoss* out);
std::string temperatureLossName(TemperatureLoss t);
bool parsePrecision(const std::string& name, nn::Precision* out);  // float | bfloat16
std::string precisionName(nn::Precision p);
bool parseSelection(const std::string& name, Selection* out);  // sample | ucb | mean | cvar
std::string selectionName(Selection s);

inline bool isDistributional(Variant v) {
  return v != Variant::kSac;
}

struct LearnerConfig {
  int obsDim = 0;
  int actDim = 0;
  Variant variant = Variant::kE2dc;
  int hidden = 256;   // width of the policy and critic layers
  int embedDim = 64;  // cosine features of the tau embedding
  int batchSize = 256;
  int numQuantiles = 64;                      // N: fractions of the predicted distribution
  int targetQuantiles = 8;                    // M: fractions per next action in the target
  int targetActions = 8;                      // K: next actions per next state in the target
  Fractions fractions = Fractions::kSampled;  // of the critic's training fractions
  double gamma = 0.99;
  double softTau = 0.005;  // target networks: theta_bar <- (1 - softTau) theta_bar + softTau theta
  double policyLr = 3e-4;
  double criticLr = 3e-4;
  double alphaLr = 3e-4;
  bool autoAlpha = true;  // tune the temperature; else use `alpha`
  TemperatureLoss temperatureLoss = TemperatureLoss::kDsac;  // sac variant: kSac
  double initialAlpha = 1.0;  // auto mode starts here (DSAC and rlkit: log_alpha = 0)
  double alpha = 0.2;         // the fixed temperature when autoAlpha is off
  double targetEntropy = std::numeric_limits<double>::quiet_NaN();  // NaN: -actDim
  bool targetPolicy =
      true;  // draw next actions from a target policy (DSAC) or the online one (SAC)
  double huberKappa = 1.0;
  int threads = 0;  // the learner's threads; 0 = auto: the machine's cores (setThreads)
  uint64_t seed = 0;
  // The float learner's large products: f32, or bf16 operands with f32 accumulation.
  nn::Precision precision = nn::Precision::kFloat;
};

struct ActorConfig {
  Selection selection = Selection::kUcb;  // of exploring decisions
  int candidates = 12;                    // L: the policy samples a scoring selection compares
  double lambda = 50.0;                   // ucb: score = mean + lambda * std
  double riskLevel = 0.25;                // cvar: the lowest fraction of quantiles averaged
  int numQuantiles = 64;                  // N fractions for the per-action summaries and the scores
  Fractions fractions = Fractions::kFixed;  // of exploring decisions' scores; evaluation: fixed
};

// Sets what a variant fixes: critic kind, M and K, target policy, and the actor's selection (ucb
// for iqn_ucb and e2dc, sample for the others).
void applyVariant(Variant v, LearnerConfig* learner, ActorConfig* actor);

// The invariants the learner and actor classes rely on (sizes > 0, a quantile critic where the
// actor needs one); fills *error naming the first bad field. User input is checked, with ranges and
// units, by the settings table (train/settings.h) before it reaches a config.
bool validate(const LearnerConfig& c, std::string* error);
bool validate(const ActorConfig& c, std::string* error);
// Whether the actor's selection needs quantiles (ucb or cvar).
bool needsQuantiles(const ActorConfig& c);
bool validate(const LearnerConfig& learner, const ActorConfig& actor, std::string* error);

double targetEntropyOf(const LearnerConfig& c);

}  // namespace rl
}  // namespace e2dc
