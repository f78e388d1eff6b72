// The Box2D bipedal walker tasks against Gymnasium's BipedalWalker-v3 facts: sizes and limits,
// the first observation, the lidar on the flat start pad, the terrain and its hardcore obstacles,
// the reward terms, a fall, the far end (reached by Gymnasium's heuristic controller), the time
// limits, refused actions and states, determinism, and resuming an episode bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/bipedal_walker_task.h"
#include "e2dc/sim/task.h"

namespace e2dc {
namespace sim {
namespace {

using namespace bipedal;
using Task2d = BipedalWalkerTask;

constexpr int kObs = 24, kAct = 4;
constexpr double kInitX = kTerrainStep * kTerrainStartpad / 2;  // the hull's starting x
constexpr double kLegH = 34 / kScale;
constexpr double kFarEnd = (kTerrainLength - kTerrainGrass) * kTerrainStep;

std::unique_ptr<Task2d> make(bool hardcore) {
  const std::string name = hardcore ? "bipedal_walker_hardcore" : "bipedal_walker";
  std::string error;
  std::unique_ptr<Task> task = makeTask(name, "", &error);
  EXPECT_TRUE(task) << error;
  auto* cast = dynamic_cast<Task2d*>(task.get());
  EXPECT_TRUE(cast) << name << " is not a BipedalWalkerTask";
  if (!cast) return nullptr;
  task.release();
  return std::unique_ptr<Task2d>(cast);
}

double hullX(const Task& t) {
  double p[3], q[4];
  t.rootPose(p, q);
  return p[0];
}

double hullY(const Task& t) {
  double p[3], q[4];
  t.rootPose(p, q);
  return p[2];
}

// Everything a run shows, for exact comparisons.
struct Trace {
  std::vector<double> obs, rewards, terms;
  std::vector<int> flags;
  bool operator==(const Trace& o) const {
    return obs == o.obs && rewards == o.rewards && terms == o.terms && flags == o.flags;
  }
};

// steps of actions from actionRng (uniform in [-1, 1]), without resetting.
Trace run(Task* task, Rng& actionRng, int steps) {
  Trace t;
  std::vector<double> obs(kObs), a(kAct);
  for (int k = 0; k < steps; ++k) {
    for (auto& v : a) v = actionRng.uniform(-1.0, 1.0);
    StepResult r;
    std::string error;
    EXPECT_TRUE(task->step(a.data(), kAct, obs.data(), &r, &error)) << error;
    t.obs.insert(t.obs.end(), obs.begin(), obs.end());
    t.rewards.push_back(r.reward);
    t.terms.insert(t.terms.end(), {r.terms.forward, r.terms.control, r.terms.healthy});
    t.flags.push_back(r.terminated + 2 * r.truncated + 4 * r.diverged);
  }
  return t;
}

// A registry task after reset(Rng(seed)) and steps uniformly random actions from Rng(actionSeed).
std::unique_ptr<Task2d> started(bool hardcore, uint64_t seed, int steps = 0,
                                uint64_t actionSeed = 1) {
  auto task = make(hardcore);
  if (!task) return nullptr;
  Rng rng(seed), actions(actionSeed);
  std::vector<double> obs(kObs);
  task->reset(rng, obs.data());
  run(task.get(), actions, steps);
  return task;
}

// Gymnasium's BipedalWalkerHeuristics (a hand-written gait that walks the normal terrain to its
// end), restated: a state machine over which leg moves, and PD targets for hips and knees.
class HeuristicGait {
 public:
  void act(const double* s, double* a) {
    const int mb = 4 + 5 * moving_, sb = 4 + 5 * (1 - moving_);
    double hipTarget[2] = {0, 0}, kneeTarget[2] = {0, 0};  // 0: none (Python's falsy None)
    if (state_ == kStayOnOneLeg) {
      hipTarget[moving_] = 1.1;
      kneeTarget[moving_] = -0.6;
      supportKnee_ += 0.03;
      if (s[2] > kSpeed) supportKnee_ += 0.03;
      supportKnee_ = std::min(supportKnee_, kSupportKnee);
      kneeTarget[1 - moving_] = supportKnee_;
      if (s[sb] < 0.10) state_ = kPutOtherDown;
    }
    if (state_ == kPutOtherDown) {
      hipTarget[moving_] = 0.1;
      kneeTarget[moving_] = kSupportKnee;
      kneeTarget[1 - moving_] = supportKnee_;
      if (s[mb + 4] != 0) {
        state_ = kPushOff;
        supportKnee_ = std::min(s[mb + 2], kSupportKnee);
      }
    }
    if (state_ == kPushOff) {
      kneeTarget[moving_] = supportKnee_;
      kneeTarget[1 - moving_] = 1.0;
      if (s[sb + 2] > 0.88 || s[2] > 1.2 * kSpeed) {
        state_ = kStayOnOneLeg;
        moving_ = 1 - moving_;
      }
    }
    double hip[2] = {0, 0}, knee[2] = {0, 0};
    for (int leg = 0; leg < 2; ++leg) {
      const double* l = s + 4 + 5 * leg;
      if (hipTarget[leg] != 0) hip[leg] = 0.9 * (hipTarget[leg] - l[0]) - 0.25 * l[1];
      if (kneeTarget[leg] != 0) knee[leg] = 4.0 * (kneeTarget[leg] - l[2]) - 0.25 * l[3];
      hip[leg] -= 0.9 * (0 - s[0]) - 1.5 * s[1];  // keep the hull level
      knee[leg] -= 15.0 * s[3];                   // damp the vertical bounce
    }
    const double raw[4] = {hip[0], knee[0], hip[1], knee[1]};
    for (int j = 0; j < 4; ++j) a[j] = std::clamp(0.5 * raw[j], -1.0, 1.0);
  }

 private:
  enum { kStayOnOneLeg, kPutOtherDown, kPushOff };
  static constexpr double kSpeed = 0.29, kSupportKnee = 0.1;
  int state_ = kStayOnOneLeg, moving_ = 0;
  double supportKnee_ = kSupportKnee;
};

TEST(BipedalWalkerTask, RegisteredWithGymnasiumSizesAndLimits) {
  for (bool hardcore : {false, true}) {
    auto task = make(hardcore);
    ASSERT_TRUE(task);
    const TaskSpec& s = task->spec();
    EXPECT_EQ(s.name, hardcore ? "bipedal_walker_hardcore" : "bipedal_walker");
    EXPECT_EQ(s.obsDim, 24);
    EXPECT_EQ(s.actDim, 4);
    EXPECT_DOUBLE_EQ(s.dt, 1.0 / 50);
    EXPECT_EQ(s.maxSteps, hardcore ? 2000 : 1600);
    int obs = 0, act = 0;
    ASSERT_TRUE(taskDims(s.name, &obs, &act));
    EXPECT_EQ(obs, 24);
    EXPECT_EQ(act, 4);
    EXPECT_EQ(defaultModelPath(s.name), "");
    std::string error;
    EXPECT_FALSE(makeTask(s.name, "models/hopper.xml", &error));
    EXPECT_NE(error.find("reads no model file"), std::string::npos) << error;
  }
}

TEST(BipedalWalkerTask, FirstObservationLayoutAndRanges) {
  for (bool hardcore : {false, true}) {
    for (uint64_t seed : {0, 1, 2, 3}) {
      SCOPED_TRACE(std::to_string(hardcore) + " seed " + std::to_string(seed));
      auto task = make(hardcore);
      ASSERT_TRUE(task);
      Rng rng(seed);
      std::vector<double> obs(kObs, NAN);
      task->reset(rng, obs.data());
      EXPECT_EQ(task->episodeStep(), 0);
      // Gymnasium's observation space: angles within pi, speeds within 5, contacts 0 or 1,
      // lidar fractions in [0, 1].
      for (int i : {0, 4, 6, 9, 11}) EXPECT_LE(std::fabs(obs[i]), M_PI) << i;
      for (int i : {1, 2, 3, 5, 7, 10, 12}) EXPECT_LE(std::fabs(obs[i]), 5.0) << i;
      for (int i : {8, 13}) EXPECT_TRUE(obs[i] == 0.0 || obs[i] == 1.0) << i << ": " << obs[i];
      for (int i = 14; i < 24; ++i) {
        EXPECT_GE(obs[i], 0.0) << i;
        EXPECT_LE(obs[i], 1.0) << i;
      }
      // Standing still after the reset step: a level hull with its origin 2 legs above the
      // pad at kInitX, a push of at most 5 N on a ~5 kg hull for one step of 1/50 s.
      EXPECT_LT(std::fabs(obs[0]), 0.01);
      EXPECT_LT(std::fabs(obs[1]), 0.01);
      EXPECT_LT(std::fabs(obs[2]), 0.01);
      EXPECT_LT(std::fabs(obs[3]), 0.05);
      EXPECT_NEAR(hullX(*task), kInitX, 0.01);
      // (The reset step pulls the legs onto their hip anchors, which lifts the hull a little.)
      EXPECT_NEAR(hullY(*task), kTerrainHeight + 2 * kLegH, 0.15);
      // Hips within their limits [-0.8, 1.1]; the knees start at angle 0, outside their range
      // [-1.6, -0.1], and the reset step brings them to the upper limit (obs: angle + 1 = 0.9).
      for (int i : {4, 9}) {
        EXPECT_GT(obs[i], -0.8);
        EXPECT_LT(obs[i], 1.1);
      }
      for (int i : {6, 11}) EXPECT_NEAR(obs[i], 0.9, 0.05) << i;
      // The feet stand on the pad; rays 0..7 fan out forward onto the flat pad, so each is
      // longer than the one before it.
      EXPECT_EQ(obs[8], 1.0);
      EXPECT_EQ(obs[13], 1.0);
      for (int i = 15; i < 22; ++i) EXPECT_GT(obs[i], obs[i - 1]) << i;
      // observe() reads the same state again.
      std::vector<double> again(kObs);
      task->observe(again.data());
      EXPECT_TRUE(again == obs);
    }
  }
}

TEST(BipedalWalkerTask, RootPoseIsTheHullInTheXzPlane) {
  auto task = started(false, 4, 30);
  ASSERT_TRUE(task);
  std::vector<double> obs(kObs);
  task->observe(obs.data());
  double p[3], q[4];
  task->rootPose(p, q);
  EXPECT_EQ(p[1], 0.0);
  const double angle = obs[0];
  ASSERT_GT(std::fabs(angle), 1e-4) << "pick a seed where the hull has tilted";
  // The quaternion (w, x, y, z) turns the hull's x axis (cos a, sin a) in Box2D's (x, y) into
  // (cos a, 0, sin a) in the world's (x, y, z).
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  EXPECT_NEAR(w * w + x * x + y * y + z * z, 1.0, 1e-12);
  const double rx = 1 - 2 * (y * y + z * z), ry = 2 * (x * y + w * z), rz = 2 * (x * z - w * y);
  EXPECT_NEAR(rx, std::cos(angle), 1e-12);
  EXPECT_NEAR(ry, 0.0, 1e-12);
  EXPECT_NEAR(rz, std::sin(angle), 1e-12);
}

TEST(BipedalWalkerTask, LidarOnTheFlatStartPad) {
  auto task = started(false, 6);
  ASSERT_TRUE(task);
  std::vector<double> obs(kObs);
  task->observe(obs.data());
  // The first kTerrainStartpad + 1 ground points are flat at kTerrainHeight.
  const BipedalTerrain& terrain = task->terrain();
  for (int i = 0; i <= kTerrainStartpad; ++i) ASSERT_EQ(terrain.y[i], kTerrainHeight) << i;
  const double padEnd = terrain.x[kTerrainStartpad];
  // Ray i leaves the hull's origin at 1.5 i / 10 rad from straight down; over flat ground h
  // below, it hits at h / cos(angle) of its 160 / SCALE, if that is within its length and the pad.
  const double range = 160 / kScale;
  int checked = 0;
  for (int wait = 0; wait < 3; ++wait) {
    const double h = hullY(*task) - kTerrainHeight, x = hullX(*task);
    for (int i = 0; i < 10; ++i) {
      const double angle = 1.5 * i / 10;
      const double fraction = h / (std::cos(angle) * range);
      if (fraction > 1 || x + h * std::tan(angle) > padEnd) continue;
      // Box2D works in float: a few 1e-8 to 1e-7 of the ray's length.
      EXPECT_NEAR(obs[14 + i], fraction, 5e-7) << "ray " << i << " after " << wait << " steps";
      ++checked;
    }
    const double stand[4] = {1, 1, -1, 1};  // legs spread to their limits, knees straight
    StepResult r;
    std::string error;
    ASSERT_TRUE(task->step(stand, kAct, obs.data(), &r, &error)) << error;
  }
  EXPECT_GE(checked, 3 * 7);  // rays 0..6 at least reach the pad from the standing height
  // Straight down is the hull's height over the ground in ray lengths.
  task->observe(obs.data());
  EXPECT_NEAR(obs[14], (hullY(*task) - kTerrainHeight) / range, 5e-7);
}

TEST(BipedalWalkerTask, NormalTerrainIsGrassOnly) {
  auto task = make(false);
  ASSERT_TRUE(task);
  std::vector<double> obs(kObs);
  for (uint64_t seed = 0; seed < 10; ++seed) {
    Rng rng(seed);
    task->reset(rng, obs.data());
    const BipedalTerrain& t = task->terrain();
    ASSERT_EQ(t.x.size(), static_cast<size_t>(kTerrainLength));
    ASSERT_EQ(t.y.size(), static_cast<size_t>(kTerrainLength));
    EXPECT_TRUE(t.polygons.empty());
    for (int i = 0; i < kTerrainLength; ++i) EXPECT_DOUBLE_EQ(t.x[i], i * kTerrainStep);
    // The grass is a damped walk around kTerrainHeight: gentle slopes only.
    for (int i = 1; i < kTerrainLength; ++i) EXPECT_LT(std::fabs(t.y[i] - t.y[i - 1]), 0.5) << i;
  }
}

TEST(BipedalWalkerTask, HardcoreTerrainHasStumpsPitsAndStairs) {
  auto task = make(true);
  ASSERT_TRUE(task);
  std::vector<double> obs(kObs);
  int stumps = 0, pitWalls = 0, stairs = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Rng rng(seed);
    task->reset(rng, obs.data());
    const BipedalTerrain& t = task->terrain();
    ASSERT_FALSE(t.polygons.empty());
    for (size_t k = 0; k < t.polygons.size(); ++k) {
      const TerrainPolygon& p = t.polygons[k];
      const auto& v = p.vertices;
      const double x = t.x[p.index], y = t.y[p.index];
      ASSERT_GT(p.index, kTerrainStartpad - 1) << "no obstacle on the start pad";
      if (p.kind == TerrainPolygon::kStump) {
        // A square of 1 or 2 steps standing on the ground where it starts.
        ++stumps;
        const double side = v[1][0] - v[0][0];
        EXPECT_TRUE(std::fabs(side - kTerrainStep) < 1e-12 ||
                    std::fabs(side - 2 * kTerrainStep) < 1e-12)
            << side;
        EXPECT_EQ(v[0][0], x);
        EXPECT_EQ(v[0][1], y);
        EXPECT_NEAR(v[2][1] - v[1][1], side, 1e-12);
        // The world has it: a ray down onto its middle stops at its top, not at the ground.
        const double cx = v[0][0] + side / 2, top = v[2][1];
        const double from[2] = {cx, top + 1}, to[2] = {cx, top - 1};
        EXPECT_NEAR(task->castRay(from, to), 0.5, 1e-5);
      } else if (p.kind == TerrainPolygon::kPitWall) {
        // Walls come in pairs 3 or 4 steps apart, 4 steps deep; the ground between drops 4 steps.
        ++pitWalls;
        if (pitWalls % 2 == 1) {
          ASSERT_LT(k + 1, t.polygons.size());
          const auto& far = t.polygons[k + 1];
          ASSERT_EQ(far.kind, TerrainPolygon::kPitWall);
          const double gap = (far.vertices[0][0] - v[0][0]) / kTerrainStep;
          EXPECT_TRUE(std::fabs(gap - 3) < 1e-9 || std::fabs(gap - 4) < 1e-9) << gap;
          EXPECT_NEAR(v[0][1] - v[2][1], 4 * kTerrainStep, 1e-12);
          const int inside = p.index + 2;
          EXPECT_NEAR(t.y[inside], y - 4 * kTerrainStep, 1e-12);
          // A ray down into the pit passes the old ground level and ends on its floor.
          const double from[2] = {t.x[inside], y + 1}, to[2] = {t.x[inside], y - 5 * kTerrainStep};
          EXPECT_NEAR(task->castRay(from, to), (1 + 4 * kTerrainStep) / (1 + 5 * kTerrainStep),
                      1e-5);
        }
      } else {
        // Steps 4 wide and one step up or down each.
        ASSERT_EQ(p.kind, TerrainPolygon::kStair);
        ++stairs;
        EXPECT_NEAR(v[1][0] - v[0][0], 4 * kTerrainStep, 1e-12);
        EXPECT_NEAR(v[0][1] - v[3][1], kTerrainStep, 1e-12);
      }
    }
  }
  EXPECT_GT(stumps, 0);
  EXPECT_GT(pitWalls, 0);
  EXPECT_EQ(pitWalls % 2, 0);
  EXPECT_GT(stairs, 0);
}

TEST(BipedalWalkerTask, SameSeedSameTerrainAndTrajectory) {
  for (bool hardcore : {false, true}) {
    SCOPED_TRACE(hardcore ? "hardcore" : "normal");
    auto a = make(hardcore), b = make(hardcore);
    ASSERT_TRUE(a && b);
    std::vector<double> oa(kObs), ob(kObs);
    Rng ra(7), rb(7), aa(11), ab(11);
    a->reset(ra, oa.data());
    b->reset(rb, ob.data());
    EXPECT_EQ(a->episodeSeed(), b->episodeSeed());
    EXPECT_TRUE(a->terrain().y == b->terrain().y);
    EXPECT_EQ(a->terrain().polygons.size(), b->terrain().polygons.size());
    EXPECT_TRUE(oa == ob);
    const Trace ta = run(a.get(), aa, 300), tb = run(b.get(), ab, 300);
    EXPECT_TRUE(ta == tb);  // exact: determinism means the same bits
    // Another seed, another terrain.
    Rng other(8);
    b->reset(other, ob.data());
    EXPECT_NE(a->episodeSeed(), b->episodeSeed());
    EXPECT_FALSE(a->terrain().y == b->terrain().y);
  }
}

TEST(BipedalWalkerTask, RewardTermsAreShapingChangeAndTorqueCost) {
  auto task = started(false, 9);
  ASSERT_TRUE(task);
  Rng actions(10);
  std::vector<double> obs(kObs), a(kAct);
  task->observe(obs.data());
  auto shaping = [&](const double* o) {
    return 130 * hullX(*task) / kScale - 5.0 * std::fabs(o[0]);
  };
  double before = shaping(obs.data());
  for (int k = 0; k < 40; ++k) {
    for (auto& v : a) v = actions.uniform(-1.5, 1.5);  // beyond 1 is clipped
    StepResult r;
    std::string error;
    ASSERT_TRUE(task->step(a.data(), kAct, obs.data(), &r, &error)) << error;
    ASSERT_FALSE(r.terminated) << "step " << k;
    double cost = 0;
    for (double v : a) cost += 0.00035 * 80 * std::min(std::fabs(v), 1.0);
    const double after = shaping(obs.data());
    EXPECT_NEAR(r.terms.forward, after - before, 1e-12) << k;
    EXPECT_NEAR(r.terms.control, -cost, 1e-15) << k;
    EXPECT_EQ(r.terms.healthy, 0.0);
    EXPECT_EQ(r.terms.contact, 0.0);
    EXPECT_EQ(r.reward, r.terms.forward + r.terms.control);
    before = after;
  }
}

TEST(BipedalWalkerTask, FallGivesMinus100AndTerminates) {
  for (bool hardcore : {false, true}) {
    SCOPED_TRACE(hardcore ? "hardcore" : "normal");
    auto task = started(hardcore, 1);
    ASSERT_TRUE(task);
    std::vector<double> obs(kObs);
    // No torque at all: the legs fold and the hull comes down on the pad.
    const double limp[4] = {0, 0, 0, 0};
    StepResult r;
    std::string error;
    int k = 0;
    for (; k < 400 && !r.terminated; ++k) {
      ASSERT_TRUE(task->step(limp, kAct, obs.data(), &r, &error)) << error;
      if (!r.terminated) {
        EXPECT_EQ(r.terms.healthy, 0.0);
      }
    }
    ASSERT_TRUE(r.terminated) << "the limp walker did not fall in 400 steps";
    EXPECT_FALSE(r.truncated);
    EXPECT_FALSE(r.diverged);
    EXPECT_EQ(r.reward, -100.0);
    EXPECT_EQ(r.terms.healthy, -100.0);
    EXPECT_EQ(r.terms.forward, 0.0);
    EXPECT_EQ(r.terms.control, 0.0);
    // It fell on the pad, not off the left edge: no point of the hull is farther than 35 px from
    // its origin, so the origin is that close to the flat ground it touched.
    EXPECT_GT(hullX(*task), 35 / kScale);
    EXPECT_LT(hullX(*task), task->terrain().x[kTerrainStartpad] - 35 / kScale);
    EXPECT_LT(hullY(*task) - kTerrainHeight, 35 / kScale);
  }
}

TEST(BipedalWalkerTask, HeuristicGaitReachesTheFarEndWithoutPenalty) {
  auto task = make(false);
  ASSERT_TRUE(task);
  for (uint64_t seed : {0, 1}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Rng rng(seed);
    std::vector<double> obs(kObs);
    task->reset(rng, obs.data());
    HeuristicGait gait;
    double a[4] = {0, 0, 0, 0}, total = 0;
    StepResult r;
    std::string error;
    int steps = 0;
    while (!r.terminated && !r.truncated) {
      ASSERT_TRUE(task->step(a, kAct, obs.data(), &r, &error)) << error;
      total += r.reward;
      ++steps;
      gait.act(obs.data(), a);
    }
    ASSERT_TRUE(r.terminated) << "truncated at x = " << hullX(*task);
    EXPECT_GT(hullX(*task), kFarEnd);
    EXPECT_EQ(r.terms.healthy, 0.0);
    EXPECT_GT(r.reward, -100.0);
    EXPECT_LT(steps, 1600);
    // The forward terms add up to 130 / SCALE per unit walked (~364 from the start to the far
    // end); the torque cost of this gait takes some 50: Gymnasium's "solved" is 300.
    EXPECT_GT(total, 300.0);
  }
}

TEST(BipedalWalkerTask, TimeLimitsAreTruncations) {
  for (bool hardcore : {false, true}) {
    SCOPED_TRACE(hardcore ? "hardcore" : "normal");
    auto task = started(hardcore, 2);
    ASSERT_TRUE(task);
    const int limit = hardcore ? 2000 : 1600;
    std::vector<double> obs(kObs);
    // Legs driven to their hip limits (one forward, one back) with straight knees: it stands.
    const double stand[4] = {1, 1, -1, 1};
    StepResult r;
    std::string error;
    for (int k = 1; k <= limit; ++k) {
      ASSERT_TRUE(task->step(stand, kAct, obs.data(), &r, &error)) << error;
      ASSERT_FALSE(r.terminated) << "fell at step " << k;
      ASSERT_EQ(r.truncated, k == limit) << "step " << k;
      EXPECT_EQ(task->episodeStep(), k);
    }
  }
}

TEST(BipedalWalkerTask, RefusesBadActionsWithoutTouchingTheState) {
  auto task = started(false, 3);
  ASSERT_TRUE(task);
  std::vector<double> obs(kObs);
  task->observe(obs.data());
  const std::vector<double> before = task->getState(), obsBefore = obs;
  StepResult r;
  std::string error;
  std::vector<double> a(5, 0.0);
  for (int n : {3, 5, 0}) {
    error.clear();
    EXPECT_FALSE(task->step(a.data(), n, obs.data(), &r, &error));
    EXPECT_NE(error.find("action has " + std::to_string(n) + " values"), std::string::npos)
        << error;
    EXPECT_NE(error.find("'bipedal_walker' takes 4"), std::string::npos) << error;
  }
  for (double bad : {std::nan(""), double(INFINITY), -double(INFINITY)}) {
    a.assign(kAct, 0.0);
    a[2] = bad;
    error.clear();
    EXPECT_FALSE(task->step(a.data(), kAct, obs.data(), &r, &error));
    EXPECT_NE(error.find("action[2]"), std::string::npos) << error;
    EXPECT_NE(error.find("not finite"), std::string::npos) << error;
  }
  EXPECT_EQ(task->episodeStep(), 0);
  EXPECT_TRUE(task->getState() == before);
  EXPECT_TRUE(obs == obsBefore);
  task->observe(obs.data());
  EXPECT_TRUE(obs == obsBefore);
}

TEST(BipedalWalkerTask, ResumesAnEpisodeBitForBit) {
  for (bool hardcore : {false, true}) {
    SCOPED_TRACE(hardcore ? "hardcore" : "normal");
    auto task = make(hardcore);
    ASSERT_TRUE(task);
    Rng rng(12), actions(13);
    std::vector<double> obs(kObs), saved(kObs), restored(kObs);
    task->reset(rng, obs.data());
    run(task.get(), actions, 120);
    ASSERT_EQ(task->episodeStep(), 120);
    const std::vector<double> state = task->getState();
    EXPECT_EQ(state.size(), 11u + 4 * 120);
    task->observe(saved.data());
    const Rng actionsAtSave = actions;
    const Trace uninterrupted = run(task.get(), actions, 80);

    // Into a fresh task, and into one in the middle of another episode.
    auto fresh = make(hardcore), busy = make(hardcore);
    ASSERT_TRUE(fresh && busy);
    Rng other(99), otherActions(98);
    busy->reset(other, obs.data());
    run(busy.get(), otherActions, 50);
    for (Task2d* t : {fresh.get(), busy.get(), task.get()}) {
      std::string error;
      ASSERT_TRUE(t->setState(state, &error)) << error;
      EXPECT_EQ(t->episodeStep(), 120);
      EXPECT_EQ(t->episodeSeed(), task->episodeSeed());
      t->observe(restored.data());
      EXPECT_TRUE(restored == saved);
      EXPECT_TRUE(t->getState() == state);
      Rng again = actionsAtSave;
      EXPECT_TRUE(run(t, again, 80) == uninterrupted);
    }
  }
}

TEST(BipedalWalkerTask, RefusesABadStateWithoutTouchingTheEpisode) {
  auto task = started(false, 14, 10);
  ASSERT_TRUE(task);
  const std::vector<double> good = task->getState();
  auto refused = [&](std::vector<double> s, const std::string& why) {
    std::string error;
    EXPECT_FALSE(task->setState(s, &error)) << why;
    EXPECT_NE(error.find(why), std::string::npos) << error;
    EXPECT_NE(error.find("'bipedal_walker'"), std::string::npos) << error;
    EXPECT_TRUE(task->getState() == good);
  };
  refused({1, 2}, "needs at least 11");
  std::vector<double> s = good;
  s.pop_back();
  refused(s, "its 10 steps need 51");
  s = good;
  s[0] = 3;
  refused(s, "not a bipedal walker state");
  s = good;
  s[1] = 1;
  refused(s, "is of bipedal_walker_hardcore");
  s = good;
  s[2] = 0.5;
  refused(s, "seed");
  s = good;
  s[4] = -1;
  refused(s, "step count");
  s = good;
  s[7] = std::nan("");
  refused(s, "value 7 is not finite");
  // A changed action, or a recorded hull the replay does not reach.
  s = good;
  s[11 + 4 * 3] = -s[11 + 4 * 3];
  refused(s, "replaying its 10 actions puts the hull at");
  s = good;
  s[5] += 1e-6;
  refused(s, "not at the recorded");
  // The episode it kept still steps on as before.
  auto twin = started(false, 14, 10);
  ASSERT_TRUE(twin);
  Rng ra(21), rb(21);
  EXPECT_TRUE(run(task.get(), ra, 20) == run(twin.get(), rb, 20));
  // The hardcore task refuses the normal task's state by name.
  auto hard = make(true);
  ASSERT_TRUE(hard);
  std::string error;
  EXPECT_FALSE(hard->setState(good, &error));
  EXPECT_NE(error.find("is of bipedal_walker"), std::string::npos) << error;
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
