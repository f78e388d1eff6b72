#include "e2dc/train/settings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "e2dc/sim/task_registry.h"
#include "e2dc/util/enum_names.h"
#include "e2dc/util/flat_yaml.h"

namespace e2dc {
namespace train {

namespace {

enum class Type { kBool, kInt, kDouble, kText, kChoice };

using SetI = void (*)(Settings&, int64_t);
using GetI = int64_t (*)(const Settings&);
using SetD = void (*)(Settings&, double);
using GetD = double (*)(const Settings&);
using SetS = void (*)(Settings&, const std::string&);
using GetS = std::string (*)(const Settings&);

struct Entry {
  const char* key;
  Type type;
  const char* unit;
  double lo, hi;             // kInt, kDouble: the inclusive range
  const EnumNames* choices;  // kChoice: the enum's names (util/enum_names.h); else null
  const char* autoWord;      // a word that stands for autoValue ("auto", "off"), or null
  double autoValue;
  unsigned programs;
  const char* doc;
  SetI setI = nullptr;  // kBool (0/1), kInt, kChoice (the enum value)
  GetI getI = nullptr;
  SetD setD = nullptr;
  GetD getD = nullptr;
  SetS setS = nullptr;
  GetS getS = nullptr;
};

constexpr unsigned T = kTrainer, L = kLearnerNode, A = kAgentNode, S = kSimNode;
constexpr double kBig = 1e12;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const EnumNames& agentModeNames() {
  static const EnumNames names = {{static_cast<int>(AgentMode::kTrain), "train"},
                                  {static_cast<int>(AgentMode::kEval), "eval"}};
  return names;
}
const EnumNames& tristateNames() {
  static const EnumNames names = {{static_cast<int>(Tristate::kAuto), "auto"},
                                  {static_cast<int>(Tristate::kOn), "true"},
                                  {static_cast<int>(Tristate::kOff), "false"}};
  return names;
}
const EnumNames& simModeNames() {
  static const EnumNames names = {{static_cast<int>(SimMode::kLockstep), "lockstep"},
                                  {static_cast<int>(SimMode::kRealtime), "realtime"}};
  return names;
}

Entry intE(const char* key, const char* unit, double lo, double hi, unsigned progs, const char* doc,
           SetI set, GetI get, const char* autoWord = nullptr, double autoValue = 0) {
  return {key, Type::kInt, unit, lo, hi, nullptr, autoWord, autoValue, progs, doc, set, get};
}
Entry dblE(const char* key, const char* unit, double lo, double hi, unsigned progs, const char* doc,
           SetD set, GetD get, const char* autoWord = nullptr, double autoValue = 0) {
  Entry e{key, Type::kDouble, unit, lo, hi, nullptr, autoWord, autoValue, progs, doc};
  e.setD = set;
  e.getD = get;
  return e;
}
Entry boolE(const char* key, unsigned progs, const char* doc, SetI set, GetI get) {
  return {key, Type::kBool, "", 0, 1, nullptr, nullptr, 0, progs, doc, set, get};
}
Entry choiceE(const char* key, const EnumNames& names, unsigned progs, const char* doc, SetI set,
              GetI get) {
  return {key, Type::kChoice, "", 0, 0, &names, nullptr, 0, progs, doc, set, get};
}
Entry textE(const char* key, unsigned progs, const char* doc, SetS set, GetS get) {
  Entry e{key, Type::kText, "", 0, 0, nullptr, nullptr, 0, progs, doc};
  e.setS = set;
  e.getS = get;
  return e;
}

// Accessors of one field, as the two captureless lambdas an entry takes.
#define E2DC_INT(f)                                                    \
  [](Settings& s, int64_t v) { s.f = static_cast<decltype(s.f)>(v); }, \
      [](const Settings& s) { return static_cast<int64_t>(s.f); }
#define E2DC_DBL(f) [](Settings& s, double v) { s.f = v; }, [](const Settings& s) { return s.f; }
#define E2DC_STR(f) \
  [](Settings& s, const std::string& v) { s.f = v; }, [](const Settings& s) { return s.f; }

const std::vector<Entry>& table() {
  static const std::vector<Entry> t = {
      // --- the task
      textE("task", T | L | A | S,
            "registered task: the core's (e2dc_task_info --list) or one of task_library's",
            E2DC_STR(task.task)),
      textE("model", T | L | A | S,
            "MJCF file replacing a MuJoCo task's own (same joints and actuators)",
            E2DC_STR(task.model)),
      textE("task_library", T | L | A | S,
            "shared libraries loaded first, each registering tasks: ':'-separated paths, or "
            "file names found on LD_LIBRARY_PATH (docs/simulators.md)",
            E2DC_STR(task.library)),
      intE("obs_dim", "values", 0, 1 << 20, L | A,
           "observation size of a simulator outside the core (0: the task's)",
           E2DC_INT(task.obsDim)),
      intE("act_dim", "values", 0, 1 << 20, L | A,
           "action size of a simulator outside the core (0: the task's)", E2DC_INT(task.actDim)),
      // --- the learner
      choiceE("variant", rl::variantNames(), T | L | A,
              "applied before every other key: critic kind, M, K, target_policy, selection, "
              "temperature_loss",
              E2DC_INT(learner.variant)),
      intE("hidden", "units", 1, 65536, T | L | A, "width of every policy and critic layer",
           E2DC_INT(learner.hidden)),
      intE("embed_dim", "features", 1, 4096, T | L | A,
           "cosine features cos(pi i tau) of the tau embedding", E2DC_INT(learner.embedDim)),
      intE("batch_size", "transitions", 1, 1 << 20, T | L, "transitions per gradient step",
           E2DC_INT(learner.batchSize)),
      intE("num_quantiles", "fractions", 1, 4096, T | L,
           "N: fractions of the critic's predicted distribution", E2DC_INT(learner.numQuantiles)),
      intE("target_quantiles", "fractions", 1, 4096, T | L,
           "M: fractions per next action in the target", E2DC_INT(learner.targetQuantiles)),
      intE("target_actions", "actions", 1, 4096, T | L,
           "K: next actions per next state in the target", E2DC_INT(learner.targetActions)),
      choiceE("fractions", rl::fractionsNames(), T | L,
              "critic fractions: sampled (random per sample, IQN's) or fixed (midpoints "
              "(i + 0.5) / N)",
              E2DC_INT(learner.fractions)),
      dblE("gamma", "", 0, 1, T | L, "discount", E2DC_DBL(learner.gamma)),
      dblE("soft_tau", "", 1e-9, 1, T | L, "target networks move this fraction per update",
           E2DC_DBL(learner.softTau)),
      dblE("policy_lr", "", 1e-12, 10, T | L, "Adam learning rate of the policy",
           E2DC_DBL(learner.policyLr)),
      dblE("critic_lr", "", 1e-12, 10, T | L, "Adam learning rate of both critics",
           E2DC_DBL(learner.criticLr)),
      dblE("alpha_lr", "", 1e-12, 10, T | L, "Adam learning rate of the temperature",
           E2DC_DBL(learner.alphaLr)),
      boolE("auto_alpha", T | L, "tune the temperature towards target_entropy",
            E2DC_INT(learner.autoAlpha)),
      dblE("initial_alpha", "", 1e-12, 1e6, T | L, "auto_alpha's starting temperature",
           E2DC_DBL(learner.initialAlpha)),
      dblE("alpha", "", 1e-12, 1e6, T | L, "the fixed temperature when auto_alpha is false",
           E2DC_DBL(learner.alpha)),
      choiceE("temperature_loss", rl::temperatureLossNames(), T | L,
              "dsac: -mean(alpha (log pi + H)); sac: rlkit's -mean(log_alpha (log pi + H))",
              E2DC_INT(learner.temperatureLoss)),
      dblE("target_entropy", "nats", -1e6, 1e6, T | L, "auto: -act_dim",
           E2DC_DBL(learner.targetEntropy), "auto", kNaN),
      boolE("target_policy", T | L, "next actions from a target policy (DSAC) or the online one",
            E2DC_INT(learner.targetPolicy)),
      dblE("huber_kappa", "", 1e-9, 1e6, T | L, "kappa of the quantile Huber loss",
           E2DC_DBL(learner.huberKappa)),
      intE("threads", "threads", 0, 1024, T | L, "learner threads (auto: the machine's cores)",
           E2DC_INT(learner.threads), "auto", 0),
      choiceE("precision", rl::precisionNames(), T | L,
              "the learner's large products: float, or bfloat16 operands with f32 accumulation",
              E2DC_INT(learner.precision)),
      intE("seed", "", 0, 9.2e18, T | L | A | S,
           "networks and sampling (a simulator: its reset noise)", E2DC_INT(learner.seed)),
      // --- acting
      choiceE("selection", rl::selectionNames(), T | A,
              "how exploring decisions choose: sample (one policy sample), or the best of "
              "ucb_candidates samples by ucb (mean + ucb_lambda std), mean or cvar (risk_level)",
              E2DC_INT(actor.selection)),
      intE("ucb_candidates", "actions", 1, 4096, T | A,
           "L: policy samples a scoring selection compares per decision",
           E2DC_INT(actor.candidates)),
      dblE("ucb_lambda", "", -1e6, 1e6, T | A, "selection ucb: score = mean + lambda * std",
           E2DC_DBL(actor.lambda)),
      dblE("risk_level", "", 1e-6, 1, T | A,
           "selection cvar: the lowest fraction of the quantiles averaged",
           E2DC_DBL(actor.riskLevel)),
      intE("summary_quantiles", "fractions", 1, 4096, T | A,
           "quantiles per candidate in the scores and the QuantileSummary",
           E2DC_INT(actor.numQuantiles)),
      choiceE("ucb_fractions", rl::fractionsNames(), T | A,
              "exploring scores at fixed midpoints or at fractions sampled per decision",
              E2DC_INT(actor.fractions)),
      // --- the training loop
      intE("steps", "steps", 0, kBig, T, "environment steps of a trainer run", E2DC_INT(run.steps)),
      intE("warmup_steps", "steps", 0, kBig, T | L | A,
           "uniform-random actions first (per agent; none once the learner has started)",
           E2DC_INT(loop.warmupSteps)),
      intE("learning_starts", "transitions", 0, kBig, T | L,
           "transitions before the first update (auto: max(warmup_steps, batch_size))",
           E2DC_INT(loop.learningStarts), "auto", -1),
      dblE("updates_per_step", "updates", 0, 1e6, T | L,
           "gradient steps per transition after learning_starts (the update-to-data ratio)",
           E2DC_DBL(loop.updatesPerStep)),
      intE("utd_slack", "transitions", 1, kBig, L,
           "transitions the agents may run ahead of the update-to-data ratio",
           E2DC_INT(loop.utdSlack)),
      intE("push_every", "updates", 1, kBig, L, "updates between weight pushes to the agents",
           E2DC_INT(loop.pushEvery)),
      intE("replay_capacity", "transitions", 1, 1e10, T | L, "transitions the replay buffer holds",
           E2DC_INT(loop.replayCapacity)),
      textE("checkpoint", T | L | A,
            "checkpoint path (learner: written and resumed; agent: its weights are read); "
            "learner_node: auto = a new file per run in $ROS_HOME/e2dc/checkpoints (with resume: "
            "the newest of this task, variant and seed)",
            E2DC_STR(loop.checkpoint)),
      intE("checkpoint_every_updates", "updates", 0, kBig, T | L,
           "write the checkpoint every this many updates (0: not by count)",
           E2DC_INT(loop.checkpointEveryUpdates)),
      dblE("checkpoint_period", "s", 0, 1e7, T | L,
           "write the checkpoint after this much training time (0: not by time)",
           E2DC_DBL(loop.checkpointPeriod)),
      dblE("checkpoint_first", "s", 0, 1e7, T | L,
           "with checkpoint_period, the first save of a (fresh or resumed) process after this "
           "much training time, then every checkpoint_period (0: a full period)",
           E2DC_DBL(loop.checkpointFirst)),
      intE("checkpoint_keep", "runs", 0, 1e6, L,
           "checkpoint: auto keeps the newest this many runs of each task, variant and seed, "
           "removing older ones after a save (0: all)",
           E2DC_INT(loop.checkpointKeep)),
      boolE("resume", T | L, "start from the checkpoint", E2DC_INT(loop.resume)),
      boolE("overwrite", T | L,
            "with resume false, replace an existing checkpoint (at the first save); without it "
            "such a start is refused",
            E2DC_INT(loop.overwrite)),
      textE("launch_id", L,
            "one per roslaunch (train.launch sets it): a learner started again under the same id "
            "(a respawn) resumes the newest checkpoint of that launch",
            E2DC_STR(loop.launchId)),
      intE("max_agents", "agents", 1, 1 << 16, L,
           "agents the learner keeps at once; transitions from more are refused",
           E2DC_INT(loop.maxAgents)),
      dblE("agent_timeout", "s", 0, 1e9, L,
           "forget an agent silent this long: no more pushes to it (0: never)",
           E2DC_DBL(loop.agentTimeout)),
      boolE("fair_share", L,
            "no agent runs more than share_slack transitions ahead of the slowest live one, so a "
            "flooding agent cannot dilute the buffer or starve the others",
            E2DC_INT(loop.fairShare)),
      intE("share_slack", "transitions", 1, kBig, L,
           "fair_share: how far an agent may run ahead of the slowest live agent",
           E2DC_INT(loop.shareSlack)),
      // --- e2dc_train
      intE("eval_every", "steps", 0, kBig, T, "deterministic evaluation period (0: never)",
           E2DC_INT(run.evalEvery)),
      intE("eval_episodes", "episodes", 1, 1e6, T, "episodes per evaluation",
           E2DC_INT(run.evalEpisodes)),
      intE("log_every", "steps", 0, kBig, T, "progress line period (0: quiet)",
           E2DC_INT(run.logEvery)),
      textE("csv", T, "evaluations as CSV (empty: none)", E2DC_STR(run.csv)),
      dblE("stop_return", "return", -1e300, 1e300, T, "stop once an evaluation reaches it",
           E2DC_DBL(run.stopReturn), "off", kNaN),
      // --- learner_node
      dblE("stats_period", "s", 0.01, 3600, L, "period of e2dc/LearnerStats on ~stats",
           E2DC_DBL(learnerNode.statsPeriod)),
      dblE("log_period", "s", 0, 86400, L, "period of the progress log line (0: quiet)",
           E2DC_DBL(learnerNode.logPeriod)),
      dblE("push_timeout", "s", 0.01, 3600, L,
           "a weight push still unanswered this long counts as timed out (training goes on)",
           E2DC_DBL(learnerNode.pushTimeout)),
      intE("transition_queue_bytes", "bytes", 1 << 16, 1e11, L,
           "received transitions waiting for the training thread, at most (more are dropped)",
           E2DC_INT(learnerNode.transitionQueueBytes)),
      textE("agents", L, "agent namespaces to push weights to from the start (space separated)",
            E2DC_STR(learnerNode.agents)),
      // --- agent_node
      choiceE("agent_mode", agentModeNames(), A,
              "train: explore and publish transitions; eval: act deterministically",
              E2DC_INT(agent.mode)),
      intE("actor_index", "", 0, 1 << 20, A, "this agent's index (its sampling stream)",
           E2DC_INT(agent.actorIndex)),
      intE("actor_threads", "threads", 1, 256, A, "threads of the actor's forward passes",
           E2DC_INT(agent.actorThreads)),
      choiceE("throttle", tristateNames(), A,
              "hold actions while the learner is behind its ratio (auto: in train mode)",
              E2DC_INT(agent.throttle)),
      choiceE("publish_transitions", tristateNames(), A,
              "publish transitions to the learner (auto: in train mode)",
              E2DC_INT(agent.publishTransitions)),
      choiceE("log_episodes", tristateNames(), A, "log every episode's return (auto: in eval mode)",
              E2DC_INT(agent.logEpisodes)),
      boolE("eval_candidates", A,
            "eval mode: act on the best of ucb_candidates samples by selection, not tanh(mu)",
            E2DC_INT(agent.evalCandidates)),
      textE("weights_file", A, "weights to start from (default: <checkpoint>.weights)",
            E2DC_STR(agent.weightsFile)),
      textE("learner_ns", A, "the learner's namespace", E2DC_STR(agent.learnerNs)),
      dblE("pull_timeout", "s", 0, 3600, A,
           "at start, wait this long for the learner's current weights (0: do not ask)",
           E2DC_DBL(agent.pullTimeout)),
      textE("key_file", L | A,
            "the stack's shared secret (created, mode 0600, when absent); auto: "
            "$ROS_HOME/e2dc.key, else ~/.ros/e2dc.key; empty: unauthenticated",
            E2DC_STR(keyFile)),
      // --- sim_node
      choiceE("sim_mode", simModeNames(), S,
              "lockstep: one step per action; realtime: step on a clock with the latest action",
              E2DC_INT(sim.mode)),
      dblE("realtime_factor", "", 1e-3, 1e3, S, "realtime mode: simulated seconds per second",
           E2DC_DBL(sim.realtimeFactor)),
      dblE("resend_period", "s", 0, 3600, S,
           "lockstep: repeat the observation while no action came (0: never)",
           E2DC_DBL(sim.resendPeriod)),
      dblE("tf_period", "s", 0, 3600, S, "least time between two tf transforms of the root body",
           E2DC_DBL(sim.tfPeriod)),
      textE("world_frame", S, "tf parent frame", E2DC_STR(sim.worldFrame)),
      textE("base_frame", S, "tf child frame (empty: <namespace>/base)", E2DC_STR(sim.baseFrame)),
      // --- /diagnostics: the period and the thresholds (train/health.h)
      dblE("diag_period", "s", 0.01, 3600, L | A | S, "period of the node's status on /diagnostics",
           E2DC_DBL(health.period)),
      dblE("diag_stall_warn", "s", 0, 1e7, L,
           "diagnostics WARN: no update this long while updates are due (0: off)",
           E2DC_DBL(health.stallWarn)),
      dblE("diag_stall_error", "s", 0, 1e7, L,
           "diagnostics ERROR: no update this long while updates are due (0: off)",
           E2DC_DBL(health.stallError)),
      dblE("diag_utd_tolerance", "", 0, 1, L,
           "diagnostics WARN: update-to-data this fraction below target, beyond utd_slack",
           E2DC_DBL(health.utdTolerance)),
      dblE("diag_held_warn", "s", 0, 1e7, A,
           "diagnostics WARN: the throttle held the action this long (0: off)",
           E2DC_DBL(health.heldWarn)),
      dblE("diag_policy_age_warn", "s", 0, 1e7, A,
           "diagnostics WARN in train mode after warm-up: weights unchanged this long (0: off)",
           E2DC_DBL(health.policyAgeWarn)),
      dblE("diag_observation_warn", "s", 0, 1e7, A,
           "diagnostics WARN: no observation from the simulator this long, counted from the "
           "agent's start when it has had none (0: off)",
           E2DC_DBL(health.observationWarn)),
  };
  return t;
}

#undef E2DC_INT
#undef E2DC_DBL
#undef E2DC_STR

// Keys that were renamed, refused with what replaces them: the meaning differed between programs
// (checkpoint_every, mode), or a bool stood for a choice (ucb).
struct Renamed {
  const char* old;
  const char* now;
};
const Renamed kRenamed[] = {
    {"checkpoint_every",
     "checkpoint_every_updates (updates) or checkpoint_period (seconds); it counted steps in "
     "e2dc_train and updates in learner_node"},
    {"mode", "sim_mode (lockstep | realtime) or agent_mode (train | eval)"},
    {"ucb",
     "selection (sample | ucb | mean | cvar): ucb: false is selection: sample, and ucb: true "
     "scores the candidates by the rule selection names"},
};

// Values of a choice that were renamed: one spelling of the fractions for both keys that take
// them (fractions, ucb_fractions: fixed | sampled).
struct RenamedValue {
  const char* key;
  const char* old;
  const char* now;
};
const RenamedValue kRenamedValues[] = {
    {"fractions", "iqn", "sampled"},
    {"fractions", "fix", "fixed"},
};

int find(const std::string& key) {
  const auto& t = table();
  for (size_t i = 0; i < t.size(); ++i)
    if (key == t[i].key) return static_cast<int>(i);
  return -1;
}

std::string fmt(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e7) return std::to_string(static_cast<int64_t>(v));
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string valueText(const Entry& e, const Settings& s) {
  switch (e.type) {
    case Type::kBool:
      return e.getI(s) ? "true" : "false";
    case Type::kInt: {
      const int64_t v = e.getI(s);
      if (e.autoWord && v == static_cast<int64_t>(e.autoValue)) return e.autoWord;
      if (std::strcmp(e.key, "seed") == 0) return std::to_string(static_cast<uint64_t>(v));
      return std::to_string(v);
    }
    case Type::kDouble: {
      const double v = e.getD(s);
      if (e.autoWord && (std::isnan(e.autoValue) ? std::isnan(v) : v == e.autoValue))
        return e.autoWord;
      return fmt(v);
    }
    case Type::kText:
      return e.getS(s);
    case Type::kChoice:
      return enumNameOf(*e.choices, static_cast<int>(e.getI(s)));
  }
  return "";
}

bool integral(double d) {
  return std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.2e18;
}

// Applies one value to s; false with *error (without the origin) for a wrong type or range.
bool apply(const Entry& e, const SettingValue& v, Settings* s, std::string* error) {
  const std::string key = e.key;
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  const std::string shown = v.kind == SettingValue::kText   ? "'" + v.text + "'"
                            : v.kind == SettingValue::kBool ? (v.b ? "true" : "false")
                            : v.kind == SettingValue::kInt  ? std::to_string(v.i)
                                                            : fmt(v.d);
  switch (e.type) {
    case Type::kBool: {
      bool b = false;
      if (v.kind == SettingValue::kBool) {
        b = v.b;
      } else if (v.kind != SettingValue::kText || !parseBool(key, v.text, &b, nullptr)) {
        return fail(key + " = " + shown + " is not true or false");
      }
      e.setI(*s, b ? 1 : 0);
      return true;
    }
    case Type::kInt: {
      int64_t x = 0;
      if (v.kind == SettingValue::kText && e.autoWord && v.text == e.autoWord) {
        e.setI(*s, static_cast<int64_t>(e.autoValue));
        return true;
      }
      long long ll = 0;
      double d = 0;
      if (v.kind == SettingValue::kInt) {
        x = v.i;
      } else if (v.kind == SettingValue::kText && parseInt(key, v.text, &ll, nullptr)) {
        x = ll;
      } else if ((v.kind == SettingValue::kDouble && integral(v.d)) ||
                 (v.kind == SettingValue::kText && parseDouble(key, v.text, &d, nullptr) &&
                  integral(d))) {
        // 1e6 from YAML or a flag: fine as long as it is a whole number.
        x = static_cast<int64_t>(v.kind == SettingValue::kDouble ? v.d : d);
      } else {
        return fail(key + " = " + shown + " is not an integer" +
                    (e.autoWord ? std::string(" (or ") + e.autoWord + ")" : ""));
      }
      if (static_cast<double>(x) < e.lo || static_cast<double>(x) > e.hi)
        return fail(key + " = " + std::to_string(x) + " is outside [" + fmt(e.lo) + ", " +
                    fmt(e.hi) + "]" + (*e.unit ? std::string(" ") + e.unit : ""));
      e.setI(*s, x);
      return true;
    }
    case Type::kDouble: {
      double d = 0;
      if (v.kind == SettingValue::kText && e.autoWord && v.text == e.autoWord) {
        e.setD(*s, e.autoValue);
        return true;
      }
      if (v.kind == SettingValue::kDouble) {
        d = v.d;
      } else if (v.kind == SettingValue::kInt) {
        d = static_cast<double>(v.i);
      } else if (v.kind != SettingValue::kText || !parseDouble(key, v.text, &d, nullptr)) {
        return fail(key + " = " + shown + " is not a number" +
                    (e.autoWord ? std::string(" (or ") + e.autoWord + ")" : ""));
      }
      if (!(d >= e.lo && d <= e.hi))
        return fail(key + " = " + fmt(d) + " is outside [" + fmt(e.lo) + ", " + fmt(e.hi) + "]" +
                    (*e.unit ? std::string(" ") + e.unit : ""));
      e.setD(*s, d);
      return true;
    }
    case Type::kText:
      if (v.kind != SettingValue::kText) return fail(key + " = " + shown + " is not a string");
      e.setS(*s, v.text);
      return true;
    case Type::kChoice: {
      std::string name = v.text;
      if (v.kind == SettingValue::kBool)
        name = v.b ? "true" : "false";  // throttle: true
      else if (v.kind != SettingValue::kText)
        name = "";
      int value = 0;
      if (parseEnumName(*e.choices, name, &value)) {
        e.setI(*s, value);
        return true;
      }
      return fail(key + " = " + shown + " is not one of " + enumNamesText(*e.choices));
    }
  }
  return fail("unreachable");
}

}  // namespace

int64_t LoopSettings::learningStartsFor(int batchSize) const {
  return learningStarts >= 0 ? learningStarts : std::max<int64_t>(warmupSteps, batchSize);
}

SettingValue SettingValue::ofText(const std::string& s) {
  SettingValue v;
  v.kind = kText;
  v.text = s;
  return v;
}
SettingValue SettingValue::ofBool(bool b) {
  SettingValue v;
  v.kind = kBool;
  v.b = b;
  return v;
}
SettingValue SettingValue::ofInt(int64_t i) {
  SettingValue v;
  v.kind = kInt;
  v.i = i;
  return v;
}
SettingValue SettingValue::ofDouble(double d) {
  SettingValue v;
  v.kind = kDouble;
  v.d = d;
  return v;
}

std::vector<SettingInfo> settingsTable() {
  std::vector<SettingInfo> out;
  const Settings defaults;
  for (const Entry& e : table()) {
    SettingInfo i;
    i.key = e.key;
    i.unit = e.unit;
    i.doc = e.doc;
    i.programs = e.programs;
    i.defaultValue = valueText(e, defaults);
    switch (e.type) {
      case Type::kBool:
        i.type = "bool";
        break;
      case Type::kInt:
        i.type = "int";
        i.range = "[" + fmt(e.lo) + ", " + fmt(e.hi) + "]";
        break;
      case Type::kDouble:
        i.type = "float";
        i.range = "[" + fmt(e.lo) + ", " + fmt(e.hi) + "]";
        break;
      case Type::kText:
        i.type = "string";
        break;
      case Type::kChoice:
        i.type = "choice";
        i.range = enumNamesText(*e.choices);
        break;
    }
    if (e.autoWord) i.range += " or " + std::string(e.autoWord);
    out.push_back(i);
  }
  return out;
}

std::string settingsMarkdown() {
  std::string out =
      "| key | type | unit | range | default | read by | meaning |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const SettingInfo& i : settingsTable()) {
    std::string by;
    const std::pair<unsigned, const char*> names[] = {
        {kTrainer, "train"}, {kLearnerNode, "learner"}, {kAgentNode, "agent"}, {kSimNode, "sim"}};
    for (const auto& n : names)
      if (i.programs & n.first) by += (by.empty() ? "" : ", ") + std::string(n.second);
    std::string range = i.range;
    for (size_t p = 0; (p = range.find('|', p)) != std::string::npos; p += 2)
      range.replace(p, 1, "\\|");
    out += "| `" + i.key + "` | " + i.type + " | " + i.unit + " | " + range + " | " +
           (i.defaultValue.empty() ? "" : "`" + i.defaultValue + "`") + " | " + by + " | " + i.doc +
           " |\n";
  }
  return out;
}

std::string settingText(const Settings& s, const std::string& key) {
  const int i = find(key);
  return i < 0 ? "" : valueText(table()[i], s);
}

bool isSettingKey(const std::string& key) {
  return find(key) >= 0;
}

bool isRenamedKey(const std::string& key) {
  for (const Renamed& r : kRenamed)
    if (key == r.old) return true;
  return false;
}

SettingsBuilder::SettingsBuilder(unsigned programs) : programs_(programs) {}

bool SettingsBuilder::add(const std::string& key, const SettingValue& value,
                          const std::string& origin, std::string* error) {
  const int i = find(key);
  if (i < 0) {
    for (const Renamed& r : kRenamed) {
      if (key == r.old) {
        if (error) *error = origin + ": '" + key + "' was renamed: use " + r.now;
        return false;
      }
    }
    if (error) *error = origin + ": unknown setting '" + key + "' (e2dc_train --help lists them)";
    return false;
  }
  const Entry& e = table()[i];
  if (!(e.programs & programs_)) return true;  // another program's key
  for (const RenamedValue& r : kRenamedValues) {
    if (key == r.key && value.kind == SettingValue::kText && value.text == r.old) {
      if (error)
        *error = origin + ": " + key + " = '" + r.old + "' was renamed: use '" + r.now + "' (" +
                 key + " takes " + enumNamesText(*e.choices) + ")";
      return false;
    }
  }
  Settings scratch;
  std::string why;
  if (!apply(e, value, &scratch, &why)) {
    if (error) *error = origin + ": " + why;
    return false;
  }
  pending_.push_back({i, value, origin});
  return true;
}

bool SettingsBuilder::addFile(const std::string& path, std::string* error) {
  std::vector<KeyValue> kvs;
  if (!readFlatYaml(path, &kvs, error)) return false;
  for (const KeyValue& kv : kvs)
    if (!addText(kv.key, kv.value, path + ":" + std::to_string(kv.line), error)) return false;
  return true;
}

ProgramFlag ProgramFlag::text(const std::string& name, std::string* to) {
  return {name, true, [to](const std::string& value, std::string*) {
            *to = value;
            return true;
          }};
}

ProgramFlag ProgramFlag::toggle(const std::string& name, bool* to) {
  return {name, false, [to](const std::string&, std::string*) { return *to = true; }};
}

bool SettingsBuilder::addFlags(int argc, const char* const* argv, bool* help, std::string* error,
                               const std::vector<ProgramFlag>& own) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      if (help) *help = true;
      return true;
    }
    const bool isFlag = a.rfind("--", 0) == 0;
    const std::string key = isFlag ? a.substr(2) : "";
    const auto flag = std::find_if(own.begin(), own.end(),
                                   [&](const ProgramFlag& f) { return isFlag && f.name == key; });
    const bool isOwn = flag != own.end();
    if (!isOwn || flag->takesValue) {
      if (!isFlag || i + 1 >= argc) {
        if (error) *error = "expected '--key value', got '" + a + "' (see --help)";
        return false;
      }
      ++i;
    }
    const std::string value = isOwn && !flag->takesValue ? "" : argv[i];
    std::string why;
    const bool ok = isOwn             ? flag->apply(value, &why)
                    : key == "config" ? addFile(value, &why)
                                      : addText(key, value, a, &why);
    if (!ok) {
      if (error) *error = why;
      return false;
    }
  }
  return true;
}

Settings SettingsBuilder::build() const {
  Settings s;
  const int variant = find("variant");
  const Pending* lastVariant = nullptr;
  for (const Pending& p : pending_)
    if (p.entry == variant) lastVariant = &p;
  if (lastVariant) {
    apply(table()[variant], lastVariant->value, &s, nullptr);
    rl::applyVariant(s.learner.variant, &s.learner, &s.actor);
  }
  for (const Pending& p : pending_)
    if (p.entry != variant) apply(table()[p.entry], p.value, &s, nullptr);
  int obs = 0, act = 0;
  if (s.task.model.empty() && sim::taskDims(s.task.task, &obs, &act)) {
    s.learner.obsDim = s.task.obsDim > 0 ? s.task.obsDim : obs;
    s.learner.actDim = s.task.actDim > 0 ? s.task.actDim : act;
  } else {
    s.learner.obsDim = s.task.obsDim;
    s.learner.actDim = s.task.actDim;
  }
  return s;
}

std::unique_ptr<sim::Task> makeTask(const TaskSettings& task, std::string* error) {
  if (!sim::loadTaskLibraries(task.library, error)) return nullptr;
  return sim::makeTask(task.task, task.model, error);
}

bool resolveSizes(Settings* s, std::string* error) {
  if (s->learner.obsDim > 0 && s->learner.actDim > 0) return true;
  std::string why;
  auto task = makeTask(s->task, &why);
  if (!task) {
    if (error)
      *error = "task = '" + s->task.task + "': " + why +
               " (set obs_dim and act_dim for a simulator outside the core)";
    return false;
  }
  s->learner.obsDim = task->spec().obsDim;
  s->learner.actDim = task->spec().actDim;
  return true;
}

bool settingsFrom(const std::vector<std::pair<std::string, std::string>>& keyValues,
                  unsigned programs, Settings* out, std::string* error) {
  SettingsBuilder b(programs);
  for (const auto& kv : keyValues)
    if (!b.addText(kv.first, kv.second, kv.first, error)) return false;
  *out = b.build();
  return true;
}

bool validate(const Settings& s, unsigned programs, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  // Ranges again, for fields set in code rather than through the builder.
  for (const Entry& e : table()) {
    if (!(e.programs & programs)) continue;
    SettingValue v;
    if (e.type == Type::kInt)
      v = SettingValue::ofInt(e.getI(s));
    else if (e.type == Type::kDouble)
      v = SettingValue::ofDouble(e.getD(s));
    else
      continue;
    if (e.autoWord && valueText(e, s) == e.autoWord) continue;
    Settings scratch;
    std::string why;
    if (!apply(e, v, &scratch, &why)) return fail(why);
  }
  const bool learning = programs & (kTrainer | kLearnerNode);
  const bool acting = programs & (kTrainer | kAgentNode);
  if ((learning || acting) && !rl::validate(s.learner, error)) return false;
  if (acting && !rl::validate(s.learner, s.actor, error)) return false;
  if (learning && s.loop.resume && s.loop.checkpoint.empty())
    return fail("resume: true needs a checkpoint path");
  if ((programs & kTrainer) && s.loop.checkpoint == "auto")
    return fail("checkpoint = 'auto' is learner_node's (a path per run); give e2dc_train a path");
  if ((programs & kLearnerNode) && s.health.stallWarn > 0 && s.health.stallError > 0 &&
      s.health.stallError < s.health.stallWarn)
    return fail("diag_stall_error = " + fmt(s.health.stallError) +
                " s is below diag_stall_warn = " + fmt(s.health.stallWarn) +
                " s: a stall turns WARN before ERROR");
  if ((s.task.obsDim > 0) != (s.task.actDim > 0))
    return fail(
        "obs_dim and act_dim are set together (a simulator outside the core) or not at all");
  return true;
}

}  // namespace train
}  // namespace e2dc
