// Every setting of every e2dc program, declared once: each key's type, unit, range, default,
// one-line documentation and the programs that read it (settings.cpp's table). The trainer's
// flags, flat YAML files and the nodes' private ROS parameters all enter through SettingsBuilder:
// values are checked against the table as they arrive (naming where they came from), the
// variant's defaults are applied before any other value whatever the order of the sources, and
// validate() checks the rules between fields once, on the finished struct.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "e2dc/rl/config.h"
#include "e2dc/train/task_factory.h"

namespace e2dc {
namespace train {

// The programs a setting is read by (a bit mask).
enum Program : unsigned {
  kTrainer = 1u << 0,      // e2dc_train and e2dc_dist_match
  kLearnerNode = 1u << 1,  // learner_node
  kAgentNode = 1u << 2,    // agent_node
  kSimNode = 1u << 3,      // sim_node (and scripts/cartpole_sim.py)
};

// The learner side of training, shared by e2dc_train and learner_node (train::LearnerLoop).
struct LoopSettings {
  int64_t replayCapacity = 1000000;    // transitions
  int64_t warmupSteps = 10000;         // steps: uniform-random actions before the policy acts
  int64_t learningStarts = -1;         // transitions before the first update; -1: auto
  double updatesPerStep = 1.0;         // updates per transition after learningStarts
  int64_t utdSlack = 10;               // transitions the agents may run ahead of the ratio
  int64_t pushEvery = 1000;            // updates between weight pushes (learner_node)
  std::string checkpoint;              // path; empty: none; auto: run_checkpoints.h
  int64_t checkpointEveryUpdates = 0;  // updates; 0: not by count
  double checkpointPeriod = 60;        // seconds of training; 0: not by time
  double checkpointFirst = 10;         // s: the first save of a process (0: after a period)
  int64_t checkpointKeep = 3;          // runs of a task/variant/seed kept in the default folder
  bool resume = false;
  bool overwrite = false;  // with resume false: replace an existing checkpoint instead of refusing
  std::string launchId;    // learner_node: one per roslaunch (train.launch); empty: none
  int64_t maxAgents = 64;  // agents the learner keeps at once
  double agentTimeout = 60;  // s: agents silent this long are forgotten (0: never)
  bool fairShare = true;     // no agent runs more than shareSlack ahead of the slowest live one
  int64_t shareSlack = 100;  // transitions
  // learningStarts with auto resolved: max(warmupSteps, batch size).
  int64_t learningStartsFor(int batchSize) const;
};

// e2dc_train only: the run's length, evaluations and output.
struct RunSettings {
  int64_t steps = 100000;    // environment steps in total
  int64_t evalEvery = 5000;  // steps; 0: never
  int64_t evalEpisodes = 10;
  int64_t logEvery = 1000;    // steps; 0: quiet
  bool logBreakdown = false;  // each progress line also gives the time by phase since the last
  std::string csv;
  double stopReturn = std::numeric_limits<double>::quiet_NaN();  // NaN: off
};

// learner_node only: what it reports and how often.
struct LearnerNodeSettings {
  double statsPeriod = 1.0;  // s
  double logPeriod = 5.0;    // s; 0: quiet
  std::string agents;        // agent namespaces known from the start, space or comma separated
  double pushTimeout = 5.0;  // s: a weight push still running this long counts as timed out
  int64_t transitionQueueBytes = 64 << 20;  // bytes of received transitions waiting for training
};

enum class AgentMode { kTrain, kEval };
enum class Tristate { kAuto, kOn, kOff };
inline bool resolve(Tristate t, bool whenAuto) {
  return t == Tristate::kAuto ? whenAuto : t == Tristate::kOn;
}

// agent_node only.
struct AgentSettings {
  AgentMode mode = AgentMode::kTrain;
  int64_t actorIndex = 0;
  int64_t actorThreads = 1;
  Tristate throttle = Tristate::kAuto;            // auto: on in train mode
  Tristate publishTransitions = Tristate::kAuto;  // auto: on in train mode
  Tristate logEpisodes = Tristate::kAuto;         // auto: on in eval mode
  bool evalCandidates = false;  // eval mode: score ucb_candidates samples instead of tanh(mu)
  std::string weightsFile;
  std::string learnerNs = "/learner";
  double pullTimeout = 5.0;  // s: wait this long for the learner's get_weights at start
};

enum class SimMode { kLockstep, kRealtime };

// sim_node (and scripts/cartpole_sim.py, which reads the same keys).
struct SimSettings {
  SimMode mode = SimMode::kLockstep;
  double realtimeFactor = 1.0;
  double resendPeriod = 1.0;  // s
  double tfPeriod = 0.02;     // s
  std::string worldFrame = "world";
  std::string baseFrame;     // empty: <namespace>/base
  bool sceneMarkers = true;  // every body on tf, and a latched marker per visual shape
  bool rayMarkers = false;   // the task's rays (the walkers' lidar) as a marker, with tf
  std::string record;        // a video of the episodes (.mp4, .gif, .png); empty: none
  int recordWidth = 480, recordHeight = 480;  // its frame, pixels
  int64_t recordEpisodes = 1;                 // episodes in it (0: until the node stops)
};

// The OK / WARN / ERROR thresholds of the nodes' /diagnostics (train/health.h). Times are
// seconds; 0 turns a check off.
struct HealthSettings {
  double period = 1;            // s between two reports of a node
  double stallWarn = 10;        // learner: no update this long while updates are due: WARN
  double stallError = 60;       // ... this long: ERROR
  double utdTolerance = 0.1;    // learner: update-to-data this fraction below target: WARN
  double heldWarn = 10;         // agent: the throttle held its action this long: WARN
  double policyAgeWarn = 600;   // agent, train mode: its weights unchanged this long: WARN
  double observationWarn = 10;  // agent: no observation this long: WARN
};

struct Settings {
  std::string keyFile;  // the shared secret; empty: unauthenticated
  TaskSettings task;
  rl::LearnerConfig learner;
  rl::ActorConfig actor;
  LoopSettings loop;
  RunSettings run;
  LearnerNodeSettings learnerNode;
  AgentSettings agent;
  SimSettings sim;
  HealthSettings health;
};

// A value as it arrives: text (flags, YAML) or typed (ROS parameters).
struct SettingValue {
  enum Kind { kText, kBool, kInt, kDouble } kind = kText;
  std::string text;
  bool b = false;
  int64_t i = 0;
  double d = 0;
  static SettingValue ofText(const std::string& s);
  static SettingValue ofBool(bool v);
  static SettingValue ofInt(int64_t v);
  static SettingValue ofDouble(double v);
};

// One row of the table, for printing and for docs/parameters.md (the rest stays in settings.cpp).
struct SettingInfo {
  std::string key, type, unit, range, defaultValue, doc;
  unsigned programs = 0;
};
std::vector<SettingInfo> settingsTable();
// The table as markdown (docs/parameters.md's table is this text; settings_test checks it).
std::string settingsMarkdown();
// The current value of a key in s, as text ("" for an unknown key).
std::string settingText(const Settings& s, const std::string& key);
bool isSettingKey(const std::string& key);
// A key that was renamed: SettingsBuilder::add refuses it with a message naming what replaces it.
bool isRenamedKey(const std::string& key);

// A program's own command-line flag, beside the settings table's keys (SettingsBuilder::addFlags):
// `--name value`, or `--name` alone for a switch. `apply` gets the value ("" for a switch) and
// returns false with *error naming what was wrong.
struct ProgramFlag {
  std::string name;  // without the leading "--"
  bool takesValue = true;
  std::function<bool(const std::string& value, std::string* error)> apply;
  static ProgramFlag text(const std::string& name, std::string* to);  // `--name VALUE` into *to
  static ProgramFlag toggle(const std::string& name, bool* to);       // `--name` sets *to
  static ProgramFlag boolean(const std::string& name, bool* to);      // `--name true|false`
  // `--name N`, an integer in [lo, hi], into *to; the message names the bounds ("must be >= lo"
  // when hi is the largest long long).
  template <class Int>
  static ProgramFlag integer(const std::string& name, long long lo, long long hi, Int* to) {
    return {name, true, [=](const std::string& value, std::string* error) {
              long long n = 0;
              if (!checkedInteger(name, value, lo, hi, &n, error)) return false;
              *to = static_cast<Int>(n);
              return true;
            }};
  }
  // `--name X`, a number in (lo, hi], into *to.
  static ProgramFlag number(const std::string& name, double lo, double hi, double* to);

 private:
  static bool checkedInteger(const std::string& name, const std::string& value, long long lo,
                             long long hi, long long* out, std::string* error);
};

class SettingsBuilder {
 public:
  // `programs`: the keys this program reads. Keys of other programs are accepted and ignored
  // (launch files load one YAML into every node); keys of no program are refused.
  explicit SettingsBuilder(unsigned programs);

  // Checks type and range now; the origin ("--steps", "config/x.yaml:12", "/learner/gamma")
  // prefixes any message.
  bool add(const std::string& key, const SettingValue& value, const std::string& origin,
           std::string* error);
  bool addText(const std::string& key, const std::string& text, const std::string& origin,
               std::string* error) {
    return add(key, SettingValue::ofText(text), origin, error);
  }
  bool addFile(const std::string& path, std::string* error);
  // `--key value` pairs and `--config FILE`, in order, and the program's own flags (`own`, looked
  // up first); "-h"/"--help" sets *help and ends the reading (the rest is not looked at).
  bool addFlags(int argc, const char* const* argv, bool* help, std::string* error,
                const std::vector<ProgramFlag>& own = {});

  // Defaults, then the (last) variant's defaults, then every other value in arrival order. The
  // observation and action sizes are train::knownTaskSizes' (0 with `model` set:
  // train::resolveTaskSizes loads the model to learn them).
  Settings build() const;

 private:
  struct Pending {
    int entry;
    SettingValue value;
    std::string origin;
  };
  unsigned programs_;
  std::vector<Pending> pending_;
};

// Settings from key/value text pairs, as if given as flags in that order (tests and tools).
bool settingsFrom(const std::vector<std::pair<std::string, std::string>>& keyValues,
                  unsigned programs, Settings* out, std::string* error);

// The rules between fields (and every range, for a struct filled in code) for these programs.
bool validate(const Settings& s, unsigned programs, std::string* error);

}  // namespace train
}  // namespace e2dc
