#include "e2dc/train/settings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

#include "e2dc/util/enum_names.h"
#include "e2dc/util/flat_yaml.h"

namespace e2dc {
namespace train {

namespace {

enum class Type { kBool, kInt, kDouble, kText, kChoice };

using IntSetter = void (*)(Settings&, int64_t);
using IntGetter = int64_t (*)(const Settings&);
using DoubleSetter = void (*)(Settings&, double);
using DoubleGetter = double (*)(const Settings&);
using TextSetter = void (*)(Settings&, const std::string&);
using TextGetter = std::string (*)(const Settings&);

struct SettingRow {
  const char* key;
  Type type;
  const char* unit;
  double lo, hi;             // kInt, kDouble: the inclusive range
  const EnumNames* choices;  // kChoice: the enum's names (util/enum_names.h); else null
  const char* autoWord;      // a word that stands for autoValue ("auto", "off"), or null
  double autoValue;
  unsigned programs;
  const char* doc;
  IntSetter setInt = nullptr;  // kBool (0/1), kInt, kChoice (the enum value)
  IntGetter getInt = nullptr;
  DoubleSetter setDouble = nullptr;
  DoubleGetter getDouble = nullptr;
  TextSetter setText = nullptr;
  TextGetter getText = nullptr;
};

constexpr unsigned kAllPrograms = kTrainer | kLearnerNode | kAgentNode | kSimNode;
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

SettingRow intSetting(const char* key, const char* unit, double lo, double hi, unsigned programs,
                      const char* doc, IntSetter set, IntGetter get, const char* autoWord = nullptr,
                      double autoValue = 0) {
  return {key, Type::kInt, unit, lo, hi, nullptr, autoWord, autoValue, programs, doc, set, get};
}
SettingRow doubleSetting(const char* key, const char* unit, double lo, double hi, unsigned programs,
                         const char* doc, DoubleSetter set, DoubleGetter get,
                         const char* autoWord = nullptr, double autoValue = 0) {
  SettingRow e{key, Type::kDouble, unit, lo, hi, nullptr, autoWord, autoValue, programs, doc};
  e.setDouble = set;
  e.getDouble = get;
  return e;
}
SettingRow boolSetting(const char* key, unsigned programs, const char* doc, IntSetter set,
                       IntGetter get) {
  return {key, Type::kBool, "", 0, 1, nullptr, nullptr, 0, programs, doc, set, get};
}
SettingRow choiceSetting(const char* key, const EnumNames& names, unsigned programs,
                         const char* doc, IntSetter set, IntGetter get) {
  return {key, Type::kChoice, "", 0, 0, &names, nullptr, 0, programs, doc, set, get};
}
SettingRow textSetting(const char* key, unsigned programs, const char* doc, TextSetter set,
                       TextGetter get) {
  SettingRow e{key, Type::kText, "", 0, 0, nullptr, nullptr, 0, programs, doc};
  e.setText = set;
  e.getText = get;
  return e;
}

// Accessors of one field, as the two captureless lambdas an entry takes.
#define E2DC_INT_FIELD(f)                                              \
  [](Settings& s, int64_t v) { s.f = static_cast<decltype(s.f)>(v); }, \
      [](const Settings& s) { return static_cast<int64_t>(s.f); }
#define E2DC_DOUBLE_FIELD(f) \
  [](Settings& s, double v) { s.f = v; }, [](const Settings& s) { return s.f; }
#define E2DC_TEXT_FIELD(f) \
  [](Settings& s, const std::string& v) { s.f = v; }, [](const Settings& s) { return s.f; }

const std::vector<SettingRow>& table() {
  static const std::vector<SettingRow> t = {
      // --- the task
      textSetting("task", kAllPrograms,
                  "registered task: the core's (e2dc_task_info --list) or one of task_library's",
                  E2DC_TEXT_FIELD(task.task)),
      textSetting("model", kAllPrograms,
                  "MJCF file replacing a MuJoCo task's own (same joints and actuators)",
                  E2DC_TEXT_FIELD(task.model)),
      textSetting("task_library", kAllPrograms,
                  "shared libraries loaded first, each registering tasks: ':'-separated paths, or "
                  "file names found on LD_LIBRARY_PATH (docs/simulators.md)",
                  E2DC_TEXT_FIELD(task.library)),
      intSetting("obs_dim", "values", 0, 1 << 20, kLearnerNode | kAgentNode,
                 "observation size of a simulator outside the core (0: the task's)",
                 E2DC_INT_FIELD(task.obsDim)),
      intSetting("act_dim", "values", 0, 1 << 20, kLearnerNode | kAgentNode,
                 "action size of a simulator outside the core (0: the task's)",
                 E2DC_INT_FIELD(task.actDim)),
      // --- the learner
      choiceSetting("variant", rl::variantNames(), kTrainer | kLearnerNode | kAgentNode,
                    "applied before every other key: critic kind, M, K, target_policy, selection, "
                    "temperature_loss",
                    E2DC_INT_FIELD(learner.variant)),
      intSetting("hidden", "units", 1, 65536, kTrainer | kLearnerNode | kAgentNode,
                 "width of every policy and critic layer", E2DC_INT_FIELD(learner.hidden)),
      intSetting("embed_dim", "features", 1, 4096, kTrainer | kLearnerNode | kAgentNode,
                 "cosine features cos(pi i tau) of the tau embedding",
                 E2DC_INT_FIELD(learner.embedDim)),
      intSetting("batch_size", "transitions", 1, 1 << 20, kTrainer | kLearnerNode,
                 "transitions per gradient step", E2DC_INT_FIELD(learner.batchSize)),
      intSetting("num_quantiles", "fractions", 1, 4096, kTrainer | kLearnerNode,
                 "N: fractions of the critic's predicted distribution",
                 E2DC_INT_FIELD(learner.numQuantiles)),
      intSetting("target_quantiles", "fractions", 1, 4096, kTrainer | kLearnerNode,
                 "M: fractions per next action in the target",
                 E2DC_INT_FIELD(learner.targetQuantiles)),
      intSetting("target_actions", "actions", 1, 4096, kTrainer | kLearnerNode,
                 "K: next actions per next state in the target",
                 E2DC_INT_FIELD(learner.targetActions)),
      choiceSetting("fractions", rl::fractionsNames(), kTrainer | kLearnerNode,
                    "critic fractions: sampled (random per sample, IQN's) or fixed (midpoints "
                    "(i + 0.5) / N)",
                    E2DC_INT_FIELD(learner.fractions)),
      doubleSetting("gamma", "", 0, 1, kTrainer | kLearnerNode, "discount",
                    E2DC_DOUBLE_FIELD(learner.gamma)),
      doubleSetting("soft_tau", "", 1e-9, 1, kTrainer | kLearnerNode,
                    "target networks move this fraction per update",
                    E2DC_DOUBLE_FIELD(learner.softTau)),
      doubleSetting("policy_lr", "", 1e-12, 10, kTrainer | kLearnerNode,
                    "Adam learning rate of the policy", E2DC_DOUBLE_FIELD(learner.policyLr)),
      doubleSetting("critic_lr", "", 1e-12, 10, kTrainer | kLearnerNode,
                    "Adam learning rate of both critics", E2DC_DOUBLE_FIELD(learner.criticLr)),
      doubleSetting("alpha_lr", "", 1e-12, 10, kTrainer | kLearnerNode,
                    "Adam learning rate of the temperature", E2DC_DOUBLE_FIELD(learner.alphaLr)),
      boolSetting("auto_alpha", kTrainer | kLearnerNode,
                  "tune the temperature towards target_entropy", E2DC_INT_FIELD(learner.autoAlpha)),
      doubleSetting("initial_alpha", "", 1e-12, 1e6, kTrainer | kLearnerNode,
                    "auto_alpha's starting temperature", E2DC_DOUBLE_FIELD(learner.initialAlpha)),
      doubleSetting("alpha", "", 1e-12, 1e6, kTrainer | kLearnerNode,
                    "the fixed temperature when auto_alpha is false",
                    E2DC_DOUBLE_FIELD(learner.alpha)),
      choiceSetting("temperature_loss", rl::temperatureLossNames(), kTrainer | kLearnerNode,
                    "dsac: -mean(alpha (log pi + H)); sac: rlkit's -mean(log_alpha (log pi + H))",
                    E2DC_INT_FIELD(learner.temperatureLoss)),
      doubleSetting("target_entropy", "nats", -1e6, 1e6, kTrainer | kLearnerNode, "auto: -act_dim",
                    E2DC_DOUBLE_FIELD(learner.targetEntropy), "auto", kNaN),
      boolSetting("target_policy", kTrainer | kLearnerNode,
                  "next actions from a target policy (DSAC) or the online one",
                  E2DC_INT_FIELD(learner.targetPolicy)),
      doubleSetting("huber_kappa", "", 1e-9, 1e6, kTrainer | kLearnerNode,
                    "kappa of the quantile Huber loss", E2DC_DOUBLE_FIELD(learner.huberKappa)),
      intSetting("threads", "threads", 0, 1024, kTrainer | kLearnerNode,
                 "learner threads (auto: the machine's cores)", E2DC_INT_FIELD(learner.threads),
                 "auto", 0),
      choiceSetting(
          "precision", rl::precisionNames(), kTrainer | kLearnerNode,
          "the learner's large products: float, or bfloat16 operands with f32 accumulation",
          E2DC_INT_FIELD(learner.precision)),
      intSetting("seed", "", 0, 9.2e18, kAllPrograms,
                 "networks and sampling (a simulator: its reset noise)",
                 E2DC_INT_FIELD(learner.seed)),
      // --- acting
      choiceSetting(
          "selection", rl::selectionNames(), kTrainer | kAgentNode,
          "how exploring decisions choose: sample (one policy sample), or the best of "
          "ucb_candidates samples by ucb (mean + ucb_lambda std), mean or cvar (risk_level)",
          E2DC_INT_FIELD(actor.selection)),
      intSetting("ucb_candidates", "actions", 1, 4096, kTrainer | kAgentNode,
                 "L: policy samples a scoring selection compares per decision",
                 E2DC_INT_FIELD(actor.candidates)),
      doubleSetting("ucb_lambda", "", -1e6, 1e6, kTrainer | kAgentNode,
                    "selection ucb: score = mean + lambda * std", E2DC_DOUBLE_FIELD(actor.lambda)),
      doubleSetting("risk_level", "", 1e-6, 1, kTrainer | kAgentNode,
                    "selection cvar: the lowest fraction of the quantiles averaged",
                    E2DC_DOUBLE_FIELD(actor.riskLevel)),
      intSetting("summary_quantiles", "fractions", 1, 4096, kTrainer | kAgentNode,
                 "quantiles per candidate in the scores and the QuantileSummary",
                 E2DC_INT_FIELD(actor.numQuantiles)),
      choiceSetting("ucb_fractions", rl::fractionsNames(), kTrainer | kAgentNode,
                    "exploring scores at fixed midpoints or at fractions sampled per decision",
                    E2DC_INT_FIELD(actor.fractions)),
      // --- the training loop
      intSetting("steps", "steps", 0, kBig, kTrainer, "environment steps of a trainer run",
                 E2DC_INT_FIELD(run.steps)),
      intSetting("warmup_steps", "steps", 0, kBig, kTrainer | kLearnerNode | kAgentNode,
                 "uniform-random actions first (per agent; none once the learner has started)",
                 E2DC_INT_FIELD(loop.warmupSteps)),
      intSetting("learning_starts", "transitions", 0, kBig, kTrainer | kLearnerNode,
                 "transitions before the first update (auto: max(warmup_steps, batch_size))",
                 E2DC_INT_FIELD(loop.learningStarts), "auto", -1),
      doubleSetting(
          "updates_per_step", "updates", 0, 1e6, kTrainer | kLearnerNode,
          "gradient steps per transition after learning_starts (the update-to-data ratio)",
          E2DC_DOUBLE_FIELD(loop.updatesPerStep)),
      intSetting("utd_slack", "transitions", 1, kBig, kLearnerNode,
                 "transitions the agents may run ahead of the update-to-data ratio",
                 E2DC_INT_FIELD(loop.utdSlack)),
      intSetting("push_every", "updates", 1, kBig, kLearnerNode,
                 "updates between weight pushes to the agents", E2DC_INT_FIELD(loop.pushEvery)),
      intSetting("replay_capacity", "transitions", 1, 1e10, kTrainer | kLearnerNode,
                 "transitions the replay buffer holds", E2DC_INT_FIELD(loop.replayCapacity)),
      textSetting(
          "checkpoint", kTrainer | kLearnerNode | kAgentNode,
          "checkpoint path (learner: written and resumed; agent: its weights are read); "
          "learner_node: auto = a new file per run in $ROS_HOME/e2dc/checkpoints (with resume: "
          "the newest of this task, variant and seed)",
          E2DC_TEXT_FIELD(loop.checkpoint)),
      intSetting("checkpoint_every_updates", "updates", 0, kBig, kTrainer | kLearnerNode,
                 "write the checkpoint every this many updates (0: not by count)",
                 E2DC_INT_FIELD(loop.checkpointEveryUpdates)),
      doubleSetting("checkpoint_period", "s", 0, 1e7, kTrainer | kLearnerNode,
                    "write the checkpoint after this much training time (0: not by time)",
                    E2DC_DOUBLE_FIELD(loop.checkpointPeriod)),
      doubleSetting(
          "checkpoint_first", "s", 0, 1e7, kTrainer | kLearnerNode,
          "with checkpoint_period, the first save of a (fresh or resumed) process after this "
          "much training time, then every checkpoint_period (0: a full period)",
          E2DC_DOUBLE_FIELD(loop.checkpointFirst)),
      intSetting("checkpoint_keep", "runs", 0, 1e6, kLearnerNode,
                 "checkpoint: auto keeps the newest this many runs of each task, variant and seed, "
                 "removing older ones after a save (0: all)",
                 E2DC_INT_FIELD(loop.checkpointKeep)),
      boolSetting("resume", kTrainer | kLearnerNode, "start from the checkpoint",
                  E2DC_INT_FIELD(loop.resume)),
      boolSetting(
          "overwrite", kTrainer | kLearnerNode,
          "with resume false, replace an existing checkpoint (at the first save); without it "
          "such a start is refused",
          E2DC_INT_FIELD(loop.overwrite)),
      textSetting(
          "launch_id", kLearnerNode,
          "one per roslaunch (train.launch sets it): a learner started again under the same id "
          "(a respawn) resumes the newest checkpoint of that launch",
          E2DC_TEXT_FIELD(loop.launchId)),
      intSetting("max_agents", "agents", 1, 1 << 16, kLearnerNode,
                 "agents the learner keeps at once; transitions from more are refused",
                 E2DC_INT_FIELD(loop.maxAgents)),
      doubleSetting("agent_timeout", "s", 0, 1e9, kLearnerNode,
                    "forget an agent silent this long: no more pushes to it (0: never)",
                    E2DC_DOUBLE_FIELD(loop.agentTimeout)),
      boolSetting(
          "fair_share", kLearnerNode,
          "no agent runs more than share_slack transitions ahead of the slowest live one, so a "
          "flooding agent cannot dilute the buffer or starve the others",
          E2DC_INT_FIELD(loop.fairShare)),
      intSetting("share_slack", "transitions", 1, kBig, kLearnerNode,
                 "fair_share: how far an agent may run ahead of the slowest live agent",
                 E2DC_INT_FIELD(loop.shareSlack)),
      // --- e2dc_train
      intSetting("eval_every", "steps", 0, kBig, kTrainer,
                 "deterministic evaluation period (0: never)", E2DC_INT_FIELD(run.evalEvery)),
      intSetting("eval_episodes", "episodes", 1, 1e6, kTrainer, "episodes per evaluation",
                 E2DC_INT_FIELD(run.evalEpisodes)),
      intSetting("log_every", "steps", 0, kBig, kTrainer, "progress line period (0: quiet)",
                 E2DC_INT_FIELD(run.logEvery)),
      boolSetting("log_breakdown", kTrainer,
                  "after each progress line, the wall time by phase since the previous one (the "
                  "run's whole is printed at its end either way)",
                  E2DC_INT_FIELD(run.logBreakdown)),
      textSetting("csv", kTrainer, "evaluations as CSV (empty: none)", E2DC_TEXT_FIELD(run.csv)),
      doubleSetting("stop_return", "return", -1e300, 1e300, kTrainer,
                    "stop once an evaluation reaches it", E2DC_DOUBLE_FIELD(run.stopReturn), "off",
                    kNaN),
      // --- learner_node
      doubleSetting("stats_period", "s", 0.01, 3600, kLearnerNode,
                    "period of e2dc/LearnerStats on ~stats",
                    E2DC_DOUBLE_FIELD(learnerNode.statsPeriod)),
      doubleSetting("log_period", "s", 0, 86400, kLearnerNode,
                    "period of the progress log line (0: quiet)",
                    E2DC_DOUBLE_FIELD(learnerNode.logPeriod)),
      doubleSetting(
          "push_timeout", "s", 0.01, 3600, kLearnerNode,
          "a weight push still unanswered this long counts as timed out (training goes on)",
          E2DC_DOUBLE_FIELD(learnerNode.pushTimeout)),
      intSetting("transition_queue_bytes", "bytes", 1 << 16, 1e11, kLearnerNode,
                 "received transitions waiting for the training thread, at most (more are dropped)",
                 E2DC_INT_FIELD(learnerNode.transitionQueueBytes)),
      textSetting("agents", kLearnerNode,
                  "agent namespaces to push weights to from the start (space separated)",
                  E2DC_TEXT_FIELD(learnerNode.agents)),
      // --- agent_node
      choiceSetting("agent_mode", agentModeNames(), kAgentNode,
                    "train: explore and publish transitions; eval: act deterministically",
                    E2DC_INT_FIELD(agent.mode)),
      intSetting("actor_index", "", 0, 1 << 20, kAgentNode,
                 "this agent's index (its sampling stream)", E2DC_INT_FIELD(agent.actorIndex)),
      intSetting("actor_threads", "threads", 1, 256, kAgentNode,
                 "threads of the actor's forward passes", E2DC_INT_FIELD(agent.actorThreads)),
      choiceSetting("throttle", tristateNames(), kAgentNode,
                    "hold actions while the learner is behind its ratio (auto: in train mode)",
                    E2DC_INT_FIELD(agent.throttle)),
      choiceSetting("publish_transitions", tristateNames(), kAgentNode,
                    "publish transitions to the learner (auto: in train mode)",
                    E2DC_INT_FIELD(agent.publishTransitions)),
      choiceSetting("log_episodes", tristateNames(), kAgentNode,
                    "log every episode's return (auto: in eval mode)",
                    E2DC_INT_FIELD(agent.logEpisodes)),
      boolSetting("eval_candidates", kAgentNode,
                  "eval mode: act on the best of ucb_candidates samples by selection, not tanh(mu)",
                  E2DC_INT_FIELD(agent.evalCandidates)),
      textSetting("weights_file", kAgentNode,
                  "weights to start from (default: <checkpoint>.weights)",
                  E2DC_TEXT_FIELD(agent.weightsFile)),
      textSetting("learner_ns", kAgentNode, "the learner's namespace",
                  E2DC_TEXT_FIELD(agent.learnerNs)),
      doubleSetting("pull_timeout", "s", 0, 3600, kAgentNode,
                    "at start, wait this long for the learner's current weights (0: do not ask)",
                    E2DC_DOUBLE_FIELD(agent.pullTimeout)),
      textSetting("key_file", kLearnerNode | kAgentNode,
                  "the stack's shared secret (created, mode 0600, when absent); auto: "
                  "$ROS_HOME/e2dc.key, else ~/.ros/e2dc.key; empty: unauthenticated",
                  E2DC_TEXT_FIELD(keyFile)),
      // --- sim_node
      choiceSetting(
          "sim_mode", simModeNames(), kSimNode,
          "lockstep: one step per action; realtime: step on a clock with the latest action",
          E2DC_INT_FIELD(sim.mode)),
      doubleSetting("realtime_factor", "", 1e-3, 1e3, kSimNode,
                    "realtime mode: simulated seconds per second",
                    E2DC_DOUBLE_FIELD(sim.realtimeFactor)),
      doubleSetting("resend_period", "s", 0, 3600, kSimNode,
                    "lockstep: repeat the observation while no action came (0: never)",
                    E2DC_DOUBLE_FIELD(sim.resendPeriod)),
      doubleSetting("tf_period", "s", 0, 3600, kSimNode,
                    "least time between two tf transforms of the bodies",
                    E2DC_DOUBLE_FIELD(sim.tfPeriod)),
      textSetting("world_frame", kSimNode, "tf parent frame", E2DC_TEXT_FIELD(sim.worldFrame)),
      textSetting("base_frame", kSimNode, "tf frame of the root body (empty: <namespace>/base)",
                  E2DC_TEXT_FIELD(sim.baseFrame)),
      boolSetting("scene_markers", kSimNode,
                  "every body on tf as <namespace>/<body> and a latched marker per visual shape on "
                  "scene_markers",
                  E2DC_INT_FIELD(sim.sceneMarkers)),
      boolSetting("ray_markers", kSimNode,
                  "the task's rays (the walkers' lidar) on scene_rays, with tf",
                  E2DC_INT_FIELD(sim.rayMarkers)),
      textSetting("record", kSimNode,
                  "a video of the episodes stepped, drawn as e2dc_record draws them (.mp4, .gif "
                  "or .png; empty: none)",
                  E2DC_TEXT_FIELD(sim.record)),
      intSetting("record_width", "pixels", 16, 4096, kSimNode,
                 "the video's frame width (even for .mp4)", E2DC_INT_FIELD(sim.recordWidth)),
      intSetting("record_height", "pixels", 16, 4096, kSimNode,
                 "the video's frame height (even for .mp4)", E2DC_INT_FIELD(sim.recordHeight)),
      intSetting("record_episodes", "episodes", 0, kBig, kSimNode,
                 "episodes in the video, then it is closed (0: until the node stops)",
                 E2DC_INT_FIELD(sim.recordEpisodes)),
      // --- /diagnostics: the period and the thresholds (train/health.h)
      doubleSetting("diag_period", "s", 0.01, 3600, kLearnerNode | kAgentNode | kSimNode,
                    "period of the node's status on /diagnostics",
                    E2DC_DOUBLE_FIELD(health.period)),
      doubleSetting("diag_stall_warn", "s", 0, 1e7, kLearnerNode,
                    "diagnostics WARN: no update this long while updates are due (0: off)",
                    E2DC_DOUBLE_FIELD(health.stallWarn)),
      doubleSetting("diag_stall_error", "s", 0, 1e7, kLearnerNode,
                    "diagnostics ERROR: no update this long while updates are due (0: off)",
                    E2DC_DOUBLE_FIELD(health.stallError)),
      doubleSetting("diag_utd_tolerance", "", 0, 1, kLearnerNode,
                    "diagnostics WARN: update-to-data this fraction below target, beyond utd_slack",
                    E2DC_DOUBLE_FIELD(health.utdTolerance)),
      doubleSetting("diag_held_warn", "s", 0, 1e7, kAgentNode,
                    "diagnostics WARN: the throttle held the action this long (0: off)",
                    E2DC_DOUBLE_FIELD(health.heldWarn)),
      doubleSetting(
          "diag_policy_age_warn", "s", 0, 1e7, kAgentNode,
          "diagnostics WARN in train mode after warm-up: weights unchanged this long (0: off)",
          E2DC_DOUBLE_FIELD(health.policyAgeWarn)),
      doubleSetting(
          "diag_observation_warn", "s", 0, 1e7, kAgentNode,
          "diagnostics WARN: no observation from the simulator this long, counted from the "
          "agent's start when it has had none (0: off)",
          E2DC_DOUBLE_FIELD(health.observationWarn)),
  };
  return t;
}

#undef E2DC_INT_FIELD
#undef E2DC_DOUBLE_FIELD
#undef E2DC_TEXT_FIELD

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

std::string valueText(const SettingRow& e, const Settings& s) {
  switch (e.type) {
    case Type::kBool:
      return e.getInt(s) ? "true" : "false";
    case Type::kInt: {
      const int64_t v = e.getInt(s);
      if (e.autoWord && v == static_cast<int64_t>(e.autoValue)) return e.autoWord;
      if (std::strcmp(e.key, "seed") == 0) return std::to_string(static_cast<uint64_t>(v));
      return std::to_string(v);
    }
    case Type::kDouble: {
      const double v = e.getDouble(s);
      if (e.autoWord && (std::isnan(e.autoValue) ? std::isnan(v) : v == e.autoValue))
        return e.autoWord;
      return fmt(v);
    }
    case Type::kText:
      return e.getText(s);
    case Type::kChoice:
      return enumNameOf(*e.choices, static_cast<int>(e.getInt(s)));
  }
  return "";
}

bool integral(double d) {
  return std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.2e18;
}

// Applies one value to s; false with *error (without the origin) for a wrong type or range.
bool apply(const SettingRow& e, const SettingValue& v, Settings* s, std::string* error) {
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
      e.setInt(*s, b ? 1 : 0);
      return true;
    }
    case Type::kInt: {
      int64_t x = 0;
      if (v.kind == SettingValue::kText && e.autoWord && v.text == e.autoWord) {
        e.setInt(*s, static_cast<int64_t>(e.autoValue));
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
      e.setInt(*s, x);
      return true;
    }
    case Type::kDouble: {
      double d = 0;
      if (v.kind == SettingValue::kText && e.autoWord && v.text == e.autoWord) {
        e.setDouble(*s, e.autoValue);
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
      e.setDouble(*s, d);
      return true;
    }
    case Type::kText:
      if (v.kind != SettingValue::kText) return fail(key + " = " + shown + " is not a string");
      e.setText(*s, v.text);
      return true;
    case Type::kChoice: {
      std::string name = v.text;
      if (v.kind == SettingValue::kBool)
        name = v.b ? "true" : "false";  // throttle: true
      else if (v.kind != SettingValue::kText)
        name = "";
      int value = 0;
      if (parseEnumName(*e.choices, name, &value)) {
        e.setInt(*s, value);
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
  for (const SettingRow& e : table()) {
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
  const SettingRow& e = table()[i];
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

ProgramFlag ProgramFlag::boolean(const std::string& name, bool* to) {
  return {name, true, [name, to](const std::string& value, std::string* error) {
            return parseBool(name, value, to, error);
          }};
}

ProgramFlag ProgramFlag::number(const std::string& name, double lo, double hi, double* to) {
  return {name, true, [=](const std::string& value, std::string* error) {
            double x = 0;
            if (!parseDouble(name, value, &x, error)) return false;
            if (!(x > lo && x <= hi)) {
              std::ostringstream why;
              why << name << " = " << value << " is invalid: must be in (" << lo << ", " << hi
                  << "]";
              *error = why.str();
              return false;
            }
            *to = x;
            return true;
          }};
}

bool ProgramFlag::checkedInteger(const std::string& name, const std::string& value, long long lo,
                                 long long hi, long long* out, std::string* error) {
  if (!parseInt(name, value, out, error)) return false;
  if (*out >= lo && *out <= hi) return true;
  *error = name + " = " + value + " is invalid: must be " +
           (hi == std::numeric_limits<long long>::max()
                ? ">= " + std::to_string(lo)
                : std::to_string(lo) + " .. " + std::to_string(hi));
  return false;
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
  knownTaskSizes(s.task, &s.learner.obsDim, &s.learner.actDim);
  return s;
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
  for (const SettingRow& e : table()) {
    if (!(e.programs & programs)) continue;
    SettingValue v;
    if (e.type == Type::kInt)
      v = SettingValue::ofInt(e.getInt(s));
    else if (e.type == Type::kDouble)
      v = SettingValue::ofDouble(e.getDouble(s));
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
