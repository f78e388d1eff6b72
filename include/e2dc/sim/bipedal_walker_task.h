// Gymnasium's BipedalWalker-v3 (and its hardcore terrain) on Box2D 2.4: a hull on two legs of two
// segments each, four motors (torque 80; speed 4 at the hips, 6 at the knees) on terrain drawn
// from the episode's seed (bipedal_terrain.h).
//
// Action (4, in [-1, 1], clipped): hip 1, knee 1, hip 2, knee 2. Each motor turns at its full
// speed in the direction of sign(a) with at most 80 * |a| torque.
// Observation (24): hull angle, 2 * angular velocity / FPS, 0.3 * v_x * (600 / SCALE) / FPS,
// 0.3 * v_y * (400 / SCALE) / FPS; per leg (1 then 2): hip angle, hip speed / 4, knee angle + 1,
// knee speed / 6, lower-leg ground contact (0 or 1); then 10 lidar fractions in [0, 1] (rays from
// the hull at 1.5 * i / 10 rad from straight down, forward, 160 / SCALE long; 1 = no hit).
// Reward terms: shaping = the change of 130 * x / SCALE - 5 * |hull angle| (x of the hull's
// origin); torque = -0.00035 * 80 * sum(clip(|a|, 0, 1)); fall = -100 on the step the walker
// falls (the hull touches the ground, or x < 0), which ends the episode: on that step Gymnasium's
// reward is -100 alone, so shaping and torque are 0 there. Reaching x > (200 - 10) * 14 / SCALE
// ends the episode without a penalty. Time limit 1600 steps (hardcore 2000): a truncation.
// Reset, as Gymnasium's: new terrain, the walker standing at the start, a random horizontal push
// U(-5, 5) on the hull, then one physics step with zero action (not counted, not rewarded).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/bipedal_terrain.h"
#include "e2dc/sim/task.h"

namespace e2dc {
namespace sim {

class BipedalWalkerTask : public Task {
 public:
  static constexpr double kFps = 50;
  static constexpr double kMotorsTorque = 80;
  static constexpr double kSpeedHip = 4;
  static constexpr double kSpeedKnee = 6;
  static constexpr double kLidarRange = 160 / bipedal::kScale;
  static constexpr int kLidarRays = 10;
  static constexpr double kInitialRandom = 5;  // the reset push is U(-5, 5)
  static constexpr double kFallPenalty = -100;
  static constexpr int kVelocityIterations = 6 * 30, kPositionIterations = 2 * 30;
  // The reward terms' indices in StepResult::terms (spec().rewardTerms names them).
  static constexpr int kShapingTerm = 0, kTorqueTerm = 1, kFallTerm = 2;

  // "bipedal_walker" or, with hardcore, "bipedal_walker_hardcore".
  explicit BipedalWalkerTask(bool hardcore);
  ~BipedalWalkerTask() override;

  const TaskSpec& spec() const override { return spec_; }
  // Draws the episode's seed from rng (one number) and builds the episode from it.
  void reset(Rng& rng, double* obs) override;
  bool step(const double* action, int actDim, double* obs, StepResult* result,
            std::string* error) override;
  void observe(double* obs) const override;
  int episodeStep() const override { return static_cast<int>(actions_.size() / kActDim); }
  // The hull's origin at (x, 0, y) and its angle as a rotation about the y axis (x-z plane).
  void rootPose(double pos[3], double quat[4]) const override;
  // Bodies hull, leg1_upper, leg1_lower, leg2_upper, leg2_lower in the x-z plane (as rootPose),
  // each fixture a polygon in Gymnasium's colours (leg 2 nearer a camera on -y), and the terrain
  // fixed in the world: the ground filled down to 0 and the obstacles. A new episode's terrain is
  // a new sceneVersion. sceneRays: the 10 lidar rays from the hull to what each hits.
  void sceneLayout(SceneLayout* layout) const override;
  uint64_t sceneVersion() const override { return sceneVersion_; }
  void bodyPoses(std::vector<Pose>* poses) const override;
  void sceneRays(std::vector<SceneRay>* rays) const override;
  // engine box2d, fps, terrain (grass, or hardcore's obstacles).
  std::vector<std::pair<std::string, std::string>> details() const override;

  // An episode is a function of its seed and its actions: the state is [tag, hardcore, seed's
  // high and low 32 bits, steps, the hull's x, y, angle, v_x, v_y and angular velocity, then
  // steps x 4 actions], and setState rebuilds the episode from the seed and replays the actions,
  // which gives the same bits as the uninterrupted run (each episode has a fresh Box2D world). It
  // refuses the state, keeping the current episode, when the replay ends elsewhere than the
  // recorded hull (a changed state, or another build of Box2D). 11 + 4 x steps values.
  std::vector<double> getState() const override;
  bool setState(const std::vector<double>& state, std::string* error) override;

  // The episode's seed (drawn by reset; 0 before the first reset) and terrain.
  uint64_t episodeSeed() const { return seed_; }
  const BipedalTerrain& terrain() const;

  // The fraction along from -> to (Box2D units) of the closest ground hit (terrain and obstacles,
  // never the walker), 1 when the segment hits nothing: what a lidar ray reads.
  double castRay(const double from[2], const double to[2]) const;

 private:
  static constexpr int kActDim = 4;
  struct Episode;  // the Box2D world and bodies (Box2D stays out of this header)

  // A fresh world for the episode of this seed, up to and including the reset step.
  void buildEpisode(uint64_t seed);
  // Motors from the action (already checked), one world step; returns the unpenalised reward
  // terms and whether the walker fell or passed the far end.
  void advance(const double* action, double* shapingChange, double* torqueCost, bool* fell,
               bool* finished);

  TaskSpec spec_;
  bool hardcore_;
  uint64_t seed_ = 0;
  uint64_t sceneVersion_ = 0;  // counts the episodes built
  std::unique_ptr<Episode> episode_;
  std::vector<double> actions_;  // every action of the episode, as given (the replay log)
};

}  // namespace sim
}  // namespace e2dc
