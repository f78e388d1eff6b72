#include "e2dc/rl/options.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "e2dc/util/flat_yaml.h"

namespace e2dc {
namespace rl {

namespace {

template <class V>
std::string str(V v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool setInt(const std::string& k, const std::string& v, int* out, std::string* e) {
  long long x;
  if (!parseInt(k, v, &x, e)) return false;
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max()) {
    if (e) *e = k + " = '" + v + "' is out of range";
    return false;
  }
  *out = static_cast<int>(x);
  return true;
}

// A named setting: the parser takes the value or the error lists the choices.
template <class E>
bool setNamed(const std::string& k, const std::string& v, bool (*parse)(const std::string&, E*),
              const char* choices, E* out, std::string* e) {
  if (parse(v, out)) return true;
  if (e) *e = k + " = '" + v + "' is not one of " + choices;
  return false;
}

}  // namespace

bool setOption(const std::string& key, const std::string& value, LearnerConfig* L, ActorConfig* A,
               std::string* error, bool* known) {
  if (known) *known = true;
  std::string* e = error;
  long long ll;
  if (key == "variant") {
    Variant v;
    if (!parseVariant(value, &v)) {
      if (e) *e = "variant = '" + value + "' is not one of sac, iqn, iqn_mtv, iqn_ucb, e2dc";
      return false;
    }
    applyVariant(v, L, A);
    return true;
  }
  if (key == "fractions")
    return setNamed(key, value, parseFractionType, "iqn, fix", &L->fractions, e);
  if (key == "precision")
    return setNamed(key, value, parsePrecision, "float, bfloat16", &L->precision, e);
  if (key == "hidden") return setInt(key, value, &L->hidden, e);
  if (key == "embed_dim") return setInt(key, value, &L->embedDim, e);
  if (key == "batch_size") return setInt(key, value, &L->batchSize, e);
  if (key == "num_quantiles") return setInt(key, value, &L->numQuantiles, e);
  if (key == "target_quantiles") return setInt(key, value, &L->targetQuantiles, e);
  if (key == "target_actions") return setInt(key, value, &L->targetActions, e);
  if (key == "threads") {
    if (value == "auto") {
      L->threads = 0;
      return true;
    }
    return setInt(key, value, &L->threads, e);
  }
  if (key == "gamma") return parseDouble(key, value, &L->gamma, e);
  if (key == "soft_tau") return parseDouble(key, value, &L->softTau, e);
  if (key == "policy_lr") return parseDouble(key, value, &L->policyLr, e);
  if (key == "critic_lr") return parseDouble(key, value, &L->criticLr, e);
  if (key == "alpha_lr") return parseDouble(key, value, &L->alphaLr, e);
  if (key == "alpha") return parseDouble(key, value, &L->alpha, e);
  if (key == "initial_alpha") return parseDouble(key, value, &L->initialAlpha, e);
  if (key == "temperature_loss")
    return setNamed(key, value, parseTemperatureLoss, "dsac, sac", &L->temperatureLoss, e);
  if (key == "target_entropy") {
    if (value == "auto") {
      L->targetEntropy = std::numeric_limits<double>::quiet_NaN();
      return true;
    }
    return parseDouble(key, value, &L->targetEntropy, e);
  }
  if (key == "huber_kappa") return parseDouble(key, value, &L->huberKappa, e);
  if (key == "auto_alpha") return parseBool(key, value, &L->autoAlpha, e);
  if (key == "target_policy") return parseBool(key, value, &L->targetPolicy, e);
  if (key == "seed") {
    if (!parseInt(key, value, &ll, e)) return false;
    L->seed = static_cast<uint64_t>(ll);
    return true;
  }
  if (key == "ucb") return parseBool(key, value, &A->ucb, e);
  if (key == "ucb_candidates") return setInt(key, value, &A->candidates, e);
  if (key == "ucb_lambda") return parseDouble(key, value, &A->lambda, e);
  if (key == "summary_quantiles") return setInt(key, value, &A->numQuantiles, e);
  if (key == "ucb_fractions")
    return setNamed(key, value, parseUcbFractions, "fixed, sampled", &A->fractions, e);
  if (known) *known = false;
  if (e) *e = "unknown setting '" + key + "'";
  return false;
}

std::vector<std::pair<std::string, std::string>> listOptions(const LearnerConfig& L,
                                                             const ActorConfig& A) {
  return {{"variant", variantName(L.variant)},
          {"hidden", str(L.hidden)},
          {"embed_dim", str(L.embedDim)},
          {"batch_size", str(L.batchSize)},
          {"num_quantiles", str(L.numQuantiles)},
          {"target_quantiles", str(L.targetQuantiles)},
          {"target_actions", str(L.targetActions)},
          {"fractions", fractionTypeName(L.fractions)},
          {"gamma", str(L.gamma)},
          {"soft_tau", str(L.softTau)},
          {"policy_lr", str(L.policyLr)},
          {"critic_lr", str(L.criticLr)},
          {"alpha_lr", str(L.alphaLr)},
          {"auto_alpha", L.autoAlpha ? "true" : "false"},
          {"alpha", str(L.alpha)},
          {"initial_alpha", str(L.initialAlpha)},
          {"temperature_loss", temperatureLossName(L.temperatureLoss)},
          {"target_entropy", std::isnan(L.targetEntropy) ? "auto" : str(L.targetEntropy)},
          {"target_policy", L.targetPolicy ? "true" : "false"},
          {"huber_kappa", str(L.huberKappa)},
          {"threads", L.threads == 0 ? "auto" : str(L.threads)},
          {"precision", precisionName(L.precision)},
          {"seed", str(L.seed)},
          {"ucb", A.ucb ? "true" : "false"},
          {"ucb_candidates", str(A.candidates)},
          {"ucb_lambda", str(A.lambda)},
          {"summary_quantiles", str(A.numQuantiles)},
          {"ucb_fractions", ucbFractionsName(A.fractions)}};
}

}  // namespace rl
}  // namespace e2dc
