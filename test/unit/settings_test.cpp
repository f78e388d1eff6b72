// Tests of the settings table: the variant first whatever the order, one meaning and unit per
// key, ranges checked before any cast, typed values as ROS gives them, the rules between fields,
// docs/parameters.md's table being the table's own, and the agent's dynamic_reconfigure knobs
// being keys.
#include "e2dc/train/settings.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace e2dc {
namespace train {
namespace {

Settings fromFlags(const std::vector<std::string>& args, unsigned programs = kTrainer) {
  std::vector<const char*> argv = {"e2dc_train"};
  for (const auto& a : args) argv.push_back(a.c_str());
  SettingsBuilder b(programs);
  std::string error;
  bool help = false;
  EXPECT_TRUE(b.addFlags(static_cast<int>(argv.size()), argv.data(), &help, &error)) << error;
  return b.build();
}

std::string refusal(const std::vector<std::pair<std::string, std::string>>& kv,
                    unsigned programs = kTrainer) {
  Settings s;
  std::string error;
  EXPECT_FALSE(settingsFrom(kv, programs, &s, &error));
  return error;
}

std::string tempFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/e2dc_settings_test_" + name;
  std::ofstream(path) << text;
  return path;
}

// The variant's defaults come first: `--target_quantiles 4 --variant e2dc` keeps M = 4.
TEST(Settings, VariantDefaultsComeFirstWhateverTheFlagOrder) {
  EXPECT_EQ(fromFlags({"--target_quantiles", "4", "--variant", "e2dc"}).learner.targetQuantiles, 4);
  EXPECT_EQ(fromFlags({"--variant", "e2dc", "--target_quantiles", "4"}).learner.targetQuantiles, 4);
  const Settings iqn = fromFlags({"--selection", "cvar", "--variant", "iqn"});
  EXPECT_EQ(iqn.actor.selection, rl::Selection::kCvar);  // iqn's is sample, the explicit flag wins
  EXPECT_EQ(iqn.learner.targetQuantiles, 64);
}

TEST(Settings, VariantFirstAcrossFilesAndFlags) {
  const std::string file = tempFile("m.yaml", "target_actions: 2\nvariant: iqn_mtv\n");
  const Settings s = fromFlags({"--target_quantiles", "3", "--config", file, "--variant", "e2dc"});
  EXPECT_EQ(s.learner.variant, rl::Variant::kE2dc);  // the last variant named
  EXPECT_EQ(s.learner.targetQuantiles, 3);
  EXPECT_EQ(s.learner.targetActions, 2);
  EXPECT_EQ(s.actor.selection, rl::Selection::kUcb);
}

TEST(Settings, LaterValuesOverrideEarlierOnes) {
  const Settings s = fromFlags({"--hidden", "32", "--hidden", "48"});
  EXPECT_EQ(s.learner.hidden, 48);
}

TEST(Settings, RenamedKeysAreRefusedWithTheirNewNames) {
  const std::string e = refusal({{"checkpoint_every", "10"}});
  EXPECT_NE(e.find("checkpoint_every_updates"), std::string::npos) << e;
  EXPECT_NE(e.find("checkpoint_period"), std::string::npos) << e;
  const std::string m = refusal({{"mode", "eval"}}, kAgentNode);
  EXPECT_NE(m.find("agent_mode"), std::string::npos) << m;
  EXPECT_NE(m.find("sim_mode"), std::string::npos) << m;
  const std::string u = refusal({{"ucb", "false"}}, kAgentNode);
  EXPECT_NE(u.find("'ucb' was renamed: use selection (sample | ucb | mean | cvar)"),
            std::string::npos)
      << u;
  EXPECT_TRUE(isRenamedKey("ucb"));
  EXPECT_TRUE(isRenamedKey("mode"));
  EXPECT_FALSE(isRenamedKey("selection"));
  EXPECT_FALSE(isRenamedKey("ucb_lamda"));
}

// One spelling of the fractions for both keys that take them: fixed | sampled.
TEST(Settings, FractionsAreSpelledFixedOrSampled) {
  Settings s;
  std::string error;
  ASSERT_TRUE(
      settingsFrom({{"fractions", "fixed"}, {"ucb_fractions", "sampled"}}, kTrainer, &s, &error))
      << error;
  EXPECT_EQ(s.learner.fractions, rl::Fractions::kFixed);
  EXPECT_EQ(s.actor.fractions, rl::Fractions::kSampled);
  EXPECT_EQ(Settings().learner.fractions, rl::Fractions::kSampled);
  EXPECT_EQ(Settings().actor.fractions, rl::Fractions::kFixed);
  const std::string iqn = refusal({{"fractions", "iqn"}});
  EXPECT_NE(iqn.find("fractions = 'iqn' was renamed: use 'sampled' (fractions takes fixed | "
                     "sampled)"),
            std::string::npos)
      << iqn;
  const std::string fix = refusal({{"fractions", "fix"}}, kLearnerNode);
  EXPECT_NE(fix.find("use 'fixed'"), std::string::npos) << fix;
  EXPECT_NE(refusal({{"ucb_fractions", "fix"}}).find("not one of fixed | sampled"),
            std::string::npos);
}

// Ranges are checked on the parsed value, before the cast to the field's type: eval_episodes
// 4294967297 is refused, not wrapped to 1.
TEST(Settings, RangesAreCheckedBeforeAnyCast) {
  const std::string e = refusal({{"eval_episodes", "4294967297"}});
  EXPECT_NE(e.find("eval_episodes"), std::string::npos) << e;
  EXPECT_NE(e.find("outside"), std::string::npos) << e;
  EXPECT_NE(refusal({{"hidden", "4294967297"}}).find("hidden"), std::string::npos);
  EXPECT_NE(refusal({{"batch_size", "0"}}).find("batch_size"), std::string::npos);
  EXPECT_NE(refusal({{"gamma", "1.5"}}).find("gamma"), std::string::npos);
  EXPECT_NE(refusal({{"gamma", "nan"}}).find("gamma"), std::string::npos);
  EXPECT_NE(refusal({{"ucb_lambda", "inf"}}).find("ucb_lambda"), std::string::npos);
  EXPECT_NE(refusal({{"risk_level", "0"}}).find("risk_level"), std::string::npos);
  EXPECT_NE(refusal({{"steps", "1.5"}}).find("not an integer"), std::string::npos);
  EXPECT_NE(refusal({{"steps", "ten"}}).find("steps"), std::string::npos);
  EXPECT_NE(refusal({{"variant", "dqn"}}).find("sac | iqn | iqn_mtv | iqn_ucb | e2dc"),
            std::string::npos);
  EXPECT_NE(refusal({{"auto_alpha", "yes please"}}).find("true or false"), std::string::npos);
}

TEST(Settings, UnknownKeysNameThemselvesAndWhereTheyCameFrom) {
  const std::string file = tempFile("typo.yaml", "hidden: 32\nucb_lamda: 3\n");
  SettingsBuilder b(kTrainer);
  std::string error;
  EXPECT_FALSE(b.addFile(file, &error));
  EXPECT_NE(error.find("ucb_lamda"), std::string::npos) << error;
  EXPECT_NE(error.find("typo.yaml:2"), std::string::npos) << error;
}

// A tool's own flags go through the same reading as the table's keys (e2dc_checkpoint_info,
// e2dc_dist_match): switches and values in any order, the table's keys beside them.
TEST(Settings, ProgramFlagsBesideTheTable) {
  std::string path, error;
  bool runs = false, help = false;
  const std::vector<ProgramFlag> own = {ProgramFlag::text("checkpoint", &path),
                                        ProgramFlag::toggle("runs", &runs),
                                        {"even", true, [](const std::string& v, std::string* why) {
                                           *why = "even = " + v + " is odd";
                                           return v.size() % 2 == 0;
                                         }}};
  auto parse = [&](std::vector<const char*> argv) {
    argv.insert(argv.begin(), "tool");
    SettingsBuilder b(kTrainer);
    error.clear();
    const bool ok = b.addFlags(static_cast<int>(argv.size()), argv.data(), &help, &error, own);
    return ok ? b.build().learner.hidden : -1;
  };
  EXPECT_EQ(parse({"--runs", "--hidden", "32", "--checkpoint", "a.ckpt", "--even", "ab"}), 32);
  EXPECT_TRUE(runs);
  EXPECT_EQ(path, "a.ckpt");  // the tool's, not the table's `checkpoint`
  EXPECT_EQ(parse({"--even", "abc"}), -1);
  EXPECT_EQ(error, "even = abc is odd");
  EXPECT_EQ(parse({"--checkpoint"}), -1);
  EXPECT_EQ(error, "expected '--key value', got '--checkpoint' (see --help)");
  EXPECT_EQ(parse({"--runs", "stray"}), -1);
  EXPECT_EQ(error, "expected '--key value', got 'stray' (see --help)");
  EXPECT_EQ(parse({"--hiden", "3"}), -1);
  EXPECT_NE(error.find("unknown setting 'hiden'"), std::string::npos) << error;
  // Help ends the reading: what follows it is not looked at.
  EXPECT_FALSE(help);
  EXPECT_EQ(parse({"--hidden", "8", "--help", "--hiden", "3"}), 8);
  EXPECT_TRUE(help);
}

// One key, one meaning: updates_per_step is a ratio (0.5 was refused by the trainer).
TEST(Settings, UpdatesPerStepIsARatioEverywhere) {
  for (unsigned p : {unsigned(kTrainer), unsigned(kLearnerNode)}) {
    Settings s;
    std::string error;
    ASSERT_TRUE(settingsFrom({{"updates_per_step", "0.5"}}, p, &s, &error)) << error;
    EXPECT_EQ(s.loop.updatesPerStep, 0.5);
  }
}

TEST(Settings, AnotherProgramsKeysAreIgnored) {
  Settings s;
  std::string error;
  ASSERT_TRUE(settingsFrom({{"sim_mode", "realtime"}, {"push_every", "7"}}, kTrainer, &s, &error))
      << error;
  EXPECT_EQ(s.sim.mode, SimMode::kLockstep);
  EXPECT_EQ(s.loop.pushEvery, Settings().loop.pushEvery);
  // ... but they are still checked as what they are when their program reads them.
  EXPECT_NE(refusal({{"sim_mode", "fast"}}, kSimNode).find("lockstep | realtime"),
            std::string::npos);
}

// ROS parameters arrive typed: an int for a float key, an integral float for an int key, a bool
// for a three-way switch.
TEST(Settings, TypedValuesAsRosGivesThem) {
  SettingsBuilder b(kAgentNode | kLearnerNode);
  std::string e;
  EXPECT_TRUE(b.add("ucb_lambda", SettingValue::ofInt(3), "/a/ucb_lambda", &e)) << e;
  EXPECT_TRUE(b.add("hidden", SettingValue::ofDouble(32.0), "/a/hidden", &e)) << e;
  EXPECT_TRUE(b.add("throttle", SettingValue::ofBool(false), "/a/throttle", &e)) << e;
  EXPECT_TRUE(b.add("eval_candidates", SettingValue::ofBool(true), "/a/eval_candidates", &e)) << e;
  EXPECT_TRUE(b.add("replay_capacity", SettingValue::ofDouble(1e6), "/a/replay", &e)) << e;
  EXPECT_FALSE(b.add("hidden", SettingValue::ofDouble(32.5), "/a/hidden", &e));
  EXPECT_NE(e.find("/a/hidden"), std::string::npos) << e;
  EXPECT_FALSE(b.add("eval_candidates", SettingValue::ofInt(1), "/a/eval_candidates", &e));
  EXPECT_FALSE(b.add("selection", SettingValue::ofBool(true), "/a/selection", &e));
  EXPECT_NE(e.find("not one of sample | ucb | mean | cvar"), std::string::npos) << e;
  EXPECT_FALSE(b.add("task", SettingValue::ofInt(1), "/a/task", &e));
  const Settings s = b.build();
  EXPECT_EQ(s.actor.lambda, 3.0);
  EXPECT_EQ(s.learner.hidden, 32);
  EXPECT_EQ(s.agent.throttle, Tristate::kOff);
  EXPECT_TRUE(s.agent.evalCandidates);
  EXPECT_EQ(s.loop.replayCapacity, 1000000);
}

TEST(Settings, AutoWords) {
  Settings s;
  std::string error;
  ASSERT_TRUE(settingsFrom({{"threads", "auto"},
                            {"target_entropy", "auto"},
                            {"learning_starts", "auto"},
                            {"stop_return", "off"}},
                           kTrainer, &s, &error))
      << error;
  EXPECT_EQ(s.learner.threads, 0);
  EXPECT_TRUE(std::isnan(s.learner.targetEntropy));
  EXPECT_EQ(s.loop.learningStarts, -1);
  EXPECT_EQ(s.loop.learningStartsFor(256), 10000);
  s.loop.warmupSteps = 10;
  EXPECT_EQ(s.loop.learningStartsFor(256), 256);
  EXPECT_TRUE(std::isnan(s.run.stopReturn));
  EXPECT_EQ(settingText(s, "threads"), "auto");
  EXPECT_EQ(settingText(s, "target_entropy"), "auto");
}

// Every key's printed default parses back to itself: the table, --help and docs/parameters.md agree
// with what the parser takes.
TEST(Settings, EveryDefaultRoundTrips) {
  const Settings defaults;
  for (const SettingInfo& i : settingsTable()) {
    SCOPED_TRACE(i.key);
    SettingsBuilder b(i.programs);
    std::string error;
    ASSERT_TRUE(b.addText(i.key, i.defaultValue, "default", &error)) << error;
    EXPECT_EQ(settingText(b.build(), i.key), i.defaultValue);
    EXPECT_FALSE(i.doc.empty());
    EXPECT_NE(i.programs, 0u);
  }
}

TEST(Settings, SizesComeFromTheRegistryWithoutAModel) {
  const Settings s = fromFlags({"--task", "humanoid"});
  EXPECT_EQ(s.learner.obsDim, 376);
  EXPECT_EQ(s.learner.actDim, 17);
  const Settings own =
      fromFlags({"--task", "hopper", "--obs_dim", "5", "--act_dim", "2"}, kLearnerNode);
  EXPECT_EQ(own.learner.obsDim, 5);
  EXPECT_EQ(own.learner.actDim, 2);
  const Settings model = fromFlags({"--task", "hopper", "--model", "/tmp/x.xml"});
  EXPECT_EQ(model.learner.obsDim, 0);  // the program loads the model to learn its sizes
}

// The rule "ucb and cvar need a quantile critic" lives in one place and is checked once.
TEST(Settings, RulesBetweenFields) {
  Settings s;
  std::string error;
  ASSERT_TRUE(settingsFrom({{"variant", "sac"}}, kTrainer, &s, &error));
  EXPECT_EQ(s.actor.selection, rl::Selection::kSample);
  EXPECT_TRUE(validate(s, kTrainer, &error)) << error;
  for (const char* scored : {"ucb", "cvar"}) {
    ASSERT_TRUE(settingsFrom({{"variant", "sac"}, {"selection", scored}}, kTrainer, &s, &error));
    EXPECT_FALSE(validate(s, kTrainer, &error)) << scored;
    EXPECT_NE(error.find("selection " + std::string(scored) + " needs a quantile critic"),
              std::string::npos)
        << error;
    EXPECT_TRUE(validate(s, kLearnerNode, &error)) << error;  // the learner does not act
  }
  ASSERT_TRUE(settingsFrom({{"variant", "sac"}, {"selection", "mean"}}, kTrainer, &s, &error));
  EXPECT_TRUE(validate(s, kTrainer, &error)) << error;  // max Q over L samples needs no quantiles
  ASSERT_TRUE(settingsFrom({{"variant", "sac"}, {"target_quantiles", "4"}}, kTrainer, &s, &error));
  EXPECT_FALSE(validate(s, kTrainer, &error));
  EXPECT_NE(error.find("target_quantiles"), std::string::npos) << error;
  ASSERT_TRUE(settingsFrom({{"resume", "true"}}, kTrainer, &s, &error));
  EXPECT_FALSE(validate(s, kTrainer, &error));
  EXPECT_NE(error.find("checkpoint"), std::string::npos) << error;
  ASSERT_TRUE(settingsFrom({{"obs_dim", "3"}}, kAgentNode, &s, &error));
  EXPECT_FALSE(validate(s, kAgentNode, &error));
  // A field set in code is range-checked by validate too.
  Settings code;
  code.run.evalEpisodes = 0;
  EXPECT_FALSE(validate(code, kTrainer, &error));
  EXPECT_NE(error.find("eval_episodes"), std::string::npos) << error;
}

TEST(Settings, ParametersPageIsTheTable) {
  std::ifstream in(std::string(E2DC_SOURCE_DIR) + "/docs/parameters.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string page = ss.str();
  const std::string begin = "<!-- settings:begin -->\n", end = "<!-- settings:end -->";
  const size_t a = page.find(begin), b = page.find(end);
  ASSERT_NE(a, std::string::npos) << "docs/parameters.md has no " << begin;
  ASSERT_NE(b, std::string::npos) << "docs/parameters.md has no " << end;
  std::istringstream inPage(page.substr(a + begin.size(), b - a - begin.size()));
  std::istringstream inTable(settingsMarkdown());
  std::string got, want;
  int line = 0;
  for (;;) {
    const bool g = static_cast<bool>(std::getline(inPage, got));
    const bool w = static_cast<bool>(std::getline(inTable, want));
    ++line;
    if (!g && !w) break;
    ASSERT_EQ(g ? got : "(end)", w ? want : "(end)")
        << "docs/parameters.md table line " << line
        << " differs; regenerate it: scripts/update_settings_table.sh (make settings-table)";
  }
}

// cfg/Agent.cfg (dynamic_reconfigure) names keys the agent reads, with the table's types, ranges,
// defaults and choices: what the server writes into the private namespace reads back at a restart.
TEST(Settings, AgentReconfigureKnobsAreAgentKeys) {
  std::ifstream in(std::string(E2DC_SOURCE_DIR) + "/cfg/Agent.cfg");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string cfg = ss.str();
  ASSERT_FALSE(cfg.empty());
  const std::regex add(
      R"re(gen\.add\(\s*"(\w+)",\s*(\w+),\s*0,\s*"[^"]*",\s*([^,)]+)(?:,\s*([^,)]+),\s*([^,)]+))?)re");
  std::vector<std::string> keys;
  for (auto m = std::sregex_iterator(cfg.begin(), cfg.end(), add); m != std::sregex_iterator();
       ++m) {
    const std::string key = (*m)[1], type = (*m)[2], dflt = (*m)[3];
    SCOPED_TRACE(key);
    keys.push_back(key);
    const auto table = settingsTable();
    auto it = std::find_if(table.begin(), table.end(),
                           [&](const SettingInfo& i) { return i.key == key; });
    ASSERT_NE(it, table.end()) << "not a settings key";
    EXPECT_TRUE(it->programs & kAgentNode);
    if (type == "bool_t") {
      EXPECT_EQ(it->type, "bool");
      EXPECT_EQ(dflt == "True" ? "true" : "false", it->defaultValue);
    } else if (type == "double_t") {
      EXPECT_EQ(it->type, "float");
      EXPECT_DOUBLE_EQ(std::stod(dflt), std::stod(it->defaultValue));
      double lo = 0, hi = 0;
      ASSERT_EQ(std::sscanf(it->range.c_str(), "[%lf, %lf]", &lo, &hi), 2) << it->range;
      EXPECT_DOUBLE_EQ(std::stod((*m)[4]), lo);
      EXPECT_DOUBLE_EQ(std::stod((*m)[5]), hi);
    } else {
      ASSERT_EQ(type, "str_t");
      EXPECT_EQ(it->type, "choice");
      EXPECT_EQ(dflt, "\"" + it->defaultValue + "\"");
      std::stringstream choices(it->range);
      for (std::string c; choices >> c;) {
        if (c == "|") continue;
        EXPECT_NE(cfg.find("str_t, \"" + c + "\""), std::string::npos) << "choice " << c;
      }
    }
  }
  EXPECT_EQ(keys,
            std::vector<std::string>({"selection", "ucb_lambda", "risk_level", "agent_mode"}));
}

TEST(Settings, StallErrorIsNotBelowStallWarn) {
  Settings s;
  std::string error;
  ASSERT_TRUE(settingsFrom({{"diag_stall_warn", "30"}, {"diag_stall_error", "20"}}, kLearnerNode,
                           &s, &error));
  EXPECT_FALSE(validate(s, kLearnerNode, &error));
  EXPECT_NE(error.find("diag_stall_error = 20 s is below diag_stall_warn = 30 s"),
            std::string::npos)
      << error;
  ASSERT_TRUE(settingsFrom({{"diag_stall_warn", "30"}, {"diag_stall_error", "0"}}, kLearnerNode, &s,
                           &error));
  EXPECT_TRUE(validate(s, kLearnerNode, &error)) << error;  // ERROR off
}

// Every key of every YAML file in the source tree (config/, test/ros/, and any added anywhere but
// the build folder and hidden ones) is a key of the table, with a valid value.
TEST(Settings, ShippedConfigsParse) {
  namespace fs = std::filesystem;
  const fs::path root = E2DC_SOURCE_DIR;
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && (name[0] == '.' || it->path() == root / "build")) {
      it.disable_recursion_pending();
      continue;
    }
    const std::string ext = it->path().extension().string();
    if (it->is_regular_file() && (ext == ".yaml" || ext == ".yml"))
      files.push_back(fs::relative(it->path(), root).string());
  }
  std::sort(files.begin(), files.end());
  // The glob finds what is there: the files a launch file or a test names among them.
  for (const char* named :
       {"config/ros.yaml", "config/variants/e2dc.yaml", "config/tasks/bipedal_walker_hardcore.yaml",
        "config/presets/smoke.yaml", "test/ros/small.yaml"})
    EXPECT_NE(std::find(files.begin(), files.end(), named), files.end()) << named;
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    SettingsBuilder b(kTrainer | kLearnerNode | kAgentNode | kSimNode);
    std::string error;
    EXPECT_TRUE(b.addFile((root / f).string(), &error)) << error;
  }
}

}  // namespace
}  // namespace train
}  // namespace e2dc
