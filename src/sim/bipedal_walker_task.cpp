#include "e2dc/sim/bipedal_walker_task.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace e2dc {
namespace sim {

namespace {

using namespace bipedal;

// Gymnasium's body geometry (pixels / SCALE) and collision filter: the walker's fixtures are
// category 0x20 and collide only with category 1, the ground.
constexpr double kHullPoly[5][2] = {{-30, +9}, {+6, +9}, {+34, +1}, {+34, -8}, {-30, -8}};
constexpr double kLegDown = -8 / kScale;
constexpr double kLegW = 8 / kScale, kLegH = 34 / kScale;
constexpr uint16 kGroundCategory = 0x0001, kWalkerCategory = 0x0020;
constexpr double kViewportW = 600, kViewportH = 400;
constexpr double kHipLimits[2] = {-0.8, 1.1}, kKneeLimits[2] = {-1.6, -0.1};
constexpr double kStateTag = 1651076197;  // "bipe": getState's first value
constexpr size_t kFingerprint = 6;        // the hull's x, y, angle and velocities
// tag, hardcore, seed high, seed low, steps, fingerprint
constexpr size_t kStateHeader = 5 + kFingerprint;

b2Vec2 vec(double x, double y) {
  return b2Vec2(static_cast<float>(x), static_cast<float>(y));
}

b2FixtureDef walkerFixture(const b2Shape* shape, float density, float friction) {
  b2FixtureDef fd;
  fd.shape = shape;
  fd.density = density;
  fd.friction = friction;
  fd.restitution = 0.0f;
  fd.filter.categoryBits = kWalkerCategory;
  fd.filter.maskBits = kGroundCategory;
  return fd;
}

b2FixtureDef groundFixture(const b2Shape* shape) {
  b2FixtureDef fd;
  fd.shape = shape;
  fd.friction = static_cast<float>(kFriction);
  fd.filter.categoryBits = kGroundCategory;
  return fd;
}

// The closest hit on a ground fixture (Gymnasium's LidarCallback): walker fixtures are skipped.
class ClosestGroundHit : public b2RayCastCallback {
 public:
  float fraction = 1.0f;
  float ReportFixture(b2Fixture* fixture, const b2Vec2& /*point*/, const b2Vec2& /*normal*/,
                      float f) override {
    if ((fixture->GetFilterData().categoryBits & kGroundCategory) == 0) return -1.0f;
    fraction = f;
    return f;
  }
};

double motorSpeed(int joint) {
  return joint % 2 == 0 ? BipedalWalkerTask::kSpeedHip : BipedalWalkerTask::kSpeedKnee;
}

double sign(double v) {
  return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0);
}

// The hull's state, which a replay must reproduce: a check that the actions replay on this build
// of Box2D (and this core) to the state they were recorded in.
void fingerprint(const b2Body* hull, double* out) {
  const b2Vec2 p = hull->GetPosition(), v = hull->GetLinearVelocity();
  const double f[kFingerprint] = {p.x, p.y, hull->GetAngle(), v.x, v.y, hull->GetAngularVelocity()};
  std::copy(f, f + kFingerprint, out);
}

// Lidar ray i of the hull at pos: 1.5 * i / 10 rad from straight down, kLidarRange long.
void lidarSegment(const b2Vec2& pos, int i, double from[2], double to[2]) {
  from[0] = pos.x;
  from[1] = pos.y;
  to[0] = pos.x + std::sin(1.5 * i / 10.0) * BipedalWalkerTask::kLidarRange;
  to[1] = pos.y - std::cos(1.5 * i / 10.0) * BipedalWalkerTask::kLidarRange;
}

}  // namespace

// One episode's world. Its contact listener is Gymnasium's ContactDetector: the hull touching
// anything (only the ground can touch it) ends the episode; a lower leg's contact flag is set when
// one of its contacts begins and cleared when one ends.
struct BipedalWalkerTask::Episode : public b2ContactListener {
  BipedalTerrain terrain;
  std::unique_ptr<b2World> world;
  b2Body* hull = nullptr;
  b2Body* legs[4] = {};             // upper 1, lower 1, upper 2, lower 2
  b2RevoluteJoint* joints[4] = {};  // hip 1, knee 1, hip 2, knee 2
  bool gameOver = false;
  bool groundContact[2] = {false, false};  // lower legs 1 and 2
  double prevShaping = 0.0;

  void BeginContact(b2Contact* c) override { touch(c, true); }
  void EndContact(b2Contact* c) override { touch(c, false); }

  void touch(b2Contact* c, bool begins) {
    const b2Body* a = c->GetFixtureA()->GetBody();
    const b2Body* b = c->GetFixtureB()->GetBody();
    if (begins && (a == hull || b == hull)) gameOver = true;
    for (int leg = 0; leg < 2; ++leg) {
      const b2Body* lower = legs[2 * leg + 1];
      if (a == lower || b == lower) groundContact[leg] = begins;
    }
  }
};

BipedalWalkerTask::BipedalWalkerTask(bool hardcore) : hardcore_(hardcore) {
  spec_.name = hardcore ? "bipedal_walker_hardcore" : "bipedal_walker";
  spec_.obsDim = 24;
  spec_.actDim = kActDim;
  spec_.dt = 1.0 / kFps;  // one Box2D step per env step
  spec_.maxSteps = hardcore ? 2000 : 1600;
  spec_.rewardTerms = {"shaping", "torque", "fall"};  // kShapingTerm, kTorqueTerm, kFallTerm
  buildEpisode(0);
}

BipedalWalkerTask::~BipedalWalkerTask() = default;

const BipedalTerrain& BipedalWalkerTask::terrain() const {
  return episode_->terrain;
}

void BipedalWalkerTask::buildEpisode(uint64_t seed) {
  seed_ = seed;
  ++sceneVersion_;
  actions_.clear();
  // A fresh world every episode: Box2D's broad phase keeps history (proxy ids, tree shape) that
  // orders its contacts, so only a world built the same way from scratch replays the same bits.
  auto ep = std::make_unique<Episode>();
  Rng rng(seed);
  ep->terrain = generateBipedalTerrain(hardcore_, rng);
  ep->world = std::make_unique<b2World>(b2Vec2(0.0f, -10.0f));
  b2World* w = ep->world.get();
  w->SetContactListener(ep.get());

  // The ground, in Gymnasium's order: obstacle polygons as the generator made them, then one
  // static body per edge of the ground line.
  b2BodyDef staticDef;
  for (const TerrainPolygon& p : ep->terrain.polygons) {
    b2Vec2 v[4];
    for (int k = 0; k < 4; ++k) v[k] = vec(p.vertices[k][0], p.vertices[k][1]);
    b2PolygonShape shape;
    shape.Set(v, 4);
    const b2FixtureDef fd = groundFixture(&shape);
    w->CreateBody(&staticDef)->CreateFixture(&fd);
  }
  const auto& tx = ep->terrain.x;
  const auto& ty = ep->terrain.y;
  for (int i = 0; i + 1 < kTerrainLength; ++i) {
    b2EdgeShape edge;
    edge.SetTwoSided(vec(tx[i], ty[i]), vec(tx[i + 1], ty[i + 1]));
    const b2FixtureDef fd = groundFixture(&edge);
    w->CreateBody(&staticDef)->CreateFixture(&fd);
  }

  // The walker, standing above the start pad, and the reset push on its hull.
  const double initX = kTerrainStep * kTerrainStartpad / 2;
  const double initY = kTerrainHeight + 2 * kLegH;
  b2Vec2 hullPoints[5];
  for (int k = 0; k < 5; ++k)
    hullPoints[k] = vec(kHullPoly[k][0] / kScale, kHullPoly[k][1] / kScale);
  b2PolygonShape hullShape;
  hullShape.Set(hullPoints, 5);
  b2BodyDef hullDef;
  hullDef.type = b2_dynamicBody;
  hullDef.position = vec(initX, initY);
  ep->hull = w->CreateBody(&hullDef);
  const b2FixtureDef hullFd = walkerFixture(&hullShape, 5.0f, 0.1f);
  ep->hull->CreateFixture(&hullFd);
  ep->hull->ApplyForceToCenter(vec(rng.uniform(-kInitialRandom, kInitialRandom), 0.0), true);

  b2PolygonShape upperShape, lowerShape;
  upperShape.SetAsBox(static_cast<float>(kLegW / 2), static_cast<float>(kLegH / 2));
  lowerShape.SetAsBox(static_cast<float>(0.8 * kLegW / 2), static_cast<float>(kLegH / 2));
  const b2FixtureDef upperFd = walkerFixture(&upperShape, 1.0f, 0.2f);
  const b2FixtureDef lowerFd = walkerFixture(&lowerShape, 1.0f, 0.2f);
  for (int leg = 0; leg < 2; ++leg) {
    const int side = leg == 0 ? -1 : +1;
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.angle = static_cast<float>(side * 0.05);
    def.position = vec(initX, initY - kLegH / 2 - kLegDown);
    b2Body* upper = w->CreateBody(&def);
    upper->CreateFixture(&upperFd);
    // Joints as Gymnasium defines them: anchors given, reference angle 0 (so the knee starts
    // outside its limit, which pulls it in during the reset step).
    b2RevoluteJointDef hip;
    hip.bodyA = ep->hull;
    hip.bodyB = upper;
    hip.localAnchorA = vec(0, kLegDown);
    hip.localAnchorB = vec(0, kLegH / 2);
    hip.enableMotor = true;
    hip.enableLimit = true;
    hip.maxMotorTorque = static_cast<float>(kMotorsTorque);
    hip.motorSpeed = static_cast<float>(side);
    hip.lowerAngle = static_cast<float>(kHipLimits[0]);
    hip.upperAngle = static_cast<float>(kHipLimits[1]);
    ep->legs[2 * leg] = upper;
    ep->joints[2 * leg] = static_cast<b2RevoluteJoint*>(w->CreateJoint(&hip));

    def.position = vec(initX, initY - kLegH * 3 / 2 - kLegDown);
    b2Body* lower = w->CreateBody(&def);
    lower->CreateFixture(&lowerFd);
    b2RevoluteJointDef knee;
    knee.bodyA = upper;
    knee.bodyB = lower;
    knee.localAnchorA = vec(0, -kLegH / 2);
    knee.localAnchorB = vec(0, kLegH / 2);
    knee.enableMotor = true;
    knee.enableLimit = true;
    knee.maxMotorTorque = static_cast<float>(kMotorsTorque);
    knee.motorSpeed = 1.0f;
    knee.lowerAngle = static_cast<float>(kKneeLimits[0]);
    knee.upperAngle = static_cast<float>(kKneeLimits[1]);
    ep->legs[2 * leg + 1] = lower;
    ep->joints[2 * leg + 1] = static_cast<b2RevoluteJoint*>(w->CreateJoint(&knee));
  }
  episode_ = std::move(ep);

  // Gymnasium's reset ends with a step of zero action: it settles the joints and sets the
  // shaping the first reward is measured from.
  const double zero[kActDim] = {0, 0, 0, 0};
  double shaping = 0.0, torque = 0.0;
  bool fell = false, finished = false;
  advance(zero, &shaping, &torque, &fell, &finished);
}

void BipedalWalkerTask::advance(const double* action, double* shapingChange, double* torqueCost,
                                bool* fell, bool* finished) {
  Episode& ep = *episode_;
  double control = 0.0;
  for (int j = 0; j < kActDim; ++j) {
    const double magnitude = std::clamp(std::fabs(action[j]), 0.0, 1.0);
    ep.joints[j]->SetMotorSpeed(static_cast<float>(motorSpeed(j) * sign(action[j])));
    ep.joints[j]->SetMaxMotorTorque(static_cast<float>(kMotorsTorque * magnitude));
    control -= 0.00035 * kMotorsTorque * magnitude;
  }
  ep.world->Step(static_cast<float>(1.0 / kFps), kVelocityIterations, kPositionIterations);

  const b2Vec2 pos = ep.hull->GetPosition();
  const double shaping = 130 * static_cast<double>(pos.x) / kScale -
                         5.0 * std::fabs(static_cast<double>(ep.hull->GetAngle()));
  *shapingChange = shaping - ep.prevShaping;
  *torqueCost = control;
  ep.prevShaping = shaping;
  *fell = ep.gameOver || pos.x < 0;
  *finished = pos.x > (kTerrainLength - kTerrainGrass) * kTerrainStep;
}

void BipedalWalkerTask::reset(Rng& rng, double* obs) {
  buildEpisode(rng.nextU64());
  observe(obs);
}

bool BipedalWalkerTask::step(const double* action, int actDim, double* obs, StepResult* result,
                             std::string* error) {
  if (!checkAction(spec_, action, actDim, error)) return false;
  *result = StepResult();
  bool fell = false, finished = false;
  advance(action, &result->terms[kShapingTerm], &result->terms[kTorqueTerm], &fell, &finished);
  actions_.insert(actions_.end(), action, action + kActDim);
  observe(obs);

  bool finite = std::isfinite(result->terms[kShapingTerm]);
  for (int i = 0; i < spec_.obsDim && finite; ++i) finite = std::isfinite(obs[i]);
  if (!finite) {
    // Nothing non-finite leaves the task: the episode ends as a failure and starts over.
    *result = StepResult();
    result->terminated = true;
    result->diverged = true;
    result->warning = "Box2D state became non-finite at step " + std::to_string(episodeStep());
    buildEpisode(seed_);
    observe(obs);
    return true;
  }
  if (fell) {
    result->terms = StepResult().terms;
    result->terms[kFallTerm] = kFallPenalty;
  }
  result->terminated = fell || finished;
  result->reward =
      result->terms[kShapingTerm] + result->terms[kTorqueTerm] + result->terms[kFallTerm];
  if (!result->terminated && episodeStep() >= spec_.maxSteps) result->truncated = true;
  return true;
}

std::vector<std::pair<std::string, std::string>> BipedalWalkerTask::details() const {
  return {{"engine", "box2d"},
          {"fps", std::to_string(static_cast<int>(kFps))},
          {"terrain", hardcore_ ? "hardcore: grass, stumps, pits and stairs" : "grass"}};
}

double BipedalWalkerTask::castRay(const double from[2], const double to[2]) const {
  ClosestGroundHit hit;
  episode_->world->RayCast(&hit, vec(from[0], from[1]), vec(to[0], to[1]));
  return hit.fraction;
}

void BipedalWalkerTask::observe(double* obs) const {
  const Episode& ep = *episode_;
  const b2Vec2 pos = ep.hull->GetPosition();
  const b2Vec2 vel = ep.hull->GetLinearVelocity();
  obs[0] = ep.hull->GetAngle();
  obs[1] = 2.0 * ep.hull->GetAngularVelocity() / kFps;
  obs[2] = 0.3 * vel.x * (kViewportW / kScale) / kFps;
  obs[3] = 0.3 * vel.y * (kViewportH / kScale) / kFps;
  for (int leg = 0; leg < 2; ++leg) {
    const b2RevoluteJoint* hip = ep.joints[2 * leg];
    const b2RevoluteJoint* knee = ep.joints[2 * leg + 1];
    double* o = obs + 4 + 5 * leg;
    o[0] = hip->GetJointAngle();
    o[1] = hip->GetJointSpeed() / kSpeedHip;
    o[2] = knee->GetJointAngle() + 1.0;
    o[3] = knee->GetJointSpeed() / kSpeedKnee;
    o[4] = ep.groundContact[leg] ? 1.0 : 0.0;
  }
  for (int i = 0; i < kLidarRays; ++i) {
    double from[2], to[2];
    lidarSegment(pos, i, from, to);
    obs[14 + i] = castRay(from, to);
  }
}

void BipedalWalkerTask::rootPose(double pos[3], double quat[4]) const {
  const b2Vec2 p = episode_->hull->GetPosition();
  const double angle = episode_->hull->GetAngle();
  pos[0] = p.x;
  pos[1] = 0.0;
  pos[2] = p.y;
  // Box2D's counter-clockwise angle in (x, y) is a rotation by -angle about the world's y axis
  // once Box2D's y is the world's z.
  quat[0] = std::cos(angle / 2);
  quat[1] = 0.0;
  quat[2] = -std::sin(angle / 2);
  quat[3] = 0.0;
}

namespace {

constexpr const char* kBodyNames[5] = {"hull", "leg1_upper", "leg1_lower", "leg2_upper",
                                       "leg2_lower"};

// A Box2D body's pose in the world: (x, y, angle) in the x-z plane, as rootPose.
Pose planarPose(double x, double y, double angle) {
  Pose p;
  p.pos[0] = x;
  p.pos[2] = y;
  p.quat[0] = std::cos(angle / 2);
  p.quat[2] = -std::sin(angle / 2);
  return p;
}

// A polygon drawn in a body's x-z plane at depth y: its (x, y) plane turned onto x-z.
SceneShape planarPolygon(std::string name, int body, double depth, double halfThickness,
                         const float rgb[3]) {
  SceneShape s;
  s.name = std::move(name);
  s.body = body;
  s.kind = ShapeKind::kPolygon;
  s.size[0] = halfThickness;
  s.local.pos[1] = depth;
  s.local.quat[0] = s.local.quat[1] = std::sqrt(0.5);  // +90 degrees about x: y -> z
  for (int i = 0; i < 3; ++i) s.rgba[i] = rgb[i] / 255.0f;
  return s;
}

// Appends the outline (x, y pairs) counter-clockwise, reversing a clockwise one.
void appendOutline(const double (*v)[2], int n, std::vector<double>* out) {
  double area = 0;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    area += v[i][0] * v[j][1] - v[j][0] * v[i][1];
  }
  for (int k = 0; k < n; ++k) {
    const int i = area >= 0 ? k : n - 1 - k;
    out->push_back(v[i][0]);
    out->push_back(v[i][1]);
  }
}

}  // namespace

void BipedalWalkerTask::sceneLayout(SceneLayout* layout) const {
  const Episode& ep = *episode_;
  layout->bodies.assign(kBodyNames, kBodyNames + 5);
  layout->shapes.clear();
  // Gymnasium's colours; the walker's fill colours (color1).
  const float hull[3] = {127, 51, 229};
  const float legs[2][3] = {{178 + 25, 101 + 25, 152 + 25}, {178 - 25, 101 - 25, 152 - 25}};
  const float ground[3] = {102, 153, 76}, obstacle[3] = {255, 255, 255};
  const b2Body* bodies[5] = {ep.hull, ep.legs[0], ep.legs[1], ep.legs[2], ep.legs[3]};
  for (int b = 0; b < 5; ++b) {
    const b2PolygonShape* poly =
        static_cast<const b2PolygonShape*>(bodies[b]->GetFixtureList()->GetShape());
    const int leg = (b - 1) / 2;
    // Leg 1 behind the hull, leg 2 in front of it, as Gymnasium draws them.
    SceneShape s = b == 0
                       ? planarPolygon("hull", 0, 0.0, 0.12, hull)
                       : planarPolygon(kBodyNames[b], b, leg == 0 ? 0.18 : -0.18, 0.05, legs[leg]);
    for (int k = 0; k < poly->m_count; ++k) {
      s.vertices.push_back(poly->m_vertices[k].x);
      s.vertices.push_back(poly->m_vertices[k].y);
    }
    layout->shapes.push_back(std::move(s));
  }
  const BipedalTerrain& t = ep.terrain;
  for (int i = 0; i + 1 < kTerrainLength; ++i) {
    const double quad[4][2] = {
        {t.x[i], t.y[i]}, {t.x[i + 1], t.y[i + 1]}, {t.x[i + 1], 0.0}, {t.x[i], 0.0}};
    SceneShape s = planarPolygon("ground_" + std::to_string(i), -1, 0.0, 1.0, ground);
    appendOutline(quad, 4, &s.vertices);
    layout->shapes.push_back(std::move(s));
  }
  for (size_t i = 0; i < t.polygons.size(); ++i) {
    double quad[4][2];
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < 2; ++c) quad[k][c] = t.polygons[i].vertices[k][c];
    SceneShape s = planarPolygon("obstacle_" + std::to_string(i), -1, 0.0, 1.0, obstacle);
    appendOutline(quad, 4, &s.vertices);
    layout->shapes.push_back(std::move(s));
  }
}

void BipedalWalkerTask::bodyPoses(std::vector<Pose>* poses) const {
  const Episode& ep = *episode_;
  const b2Body* bodies[5] = {ep.hull, ep.legs[0], ep.legs[1], ep.legs[2], ep.legs[3]};
  poses->resize(5);
  for (int b = 0; b < 5; ++b) {
    const b2Vec2 p = bodies[b]->GetPosition();
    (*poses)[b] = planarPose(p.x, p.y, bodies[b]->GetAngle());
  }
}

void BipedalWalkerTask::sceneRays(std::vector<SceneRay>* rays) const {
  const b2Vec2 pos = episode_->hull->GetPosition();
  rays->resize(kLidarRays);
  for (int i = 0; i < kLidarRays; ++i) {
    double from[2], to[2];
    lidarSegment(pos, i, from, to);
    const double f = castRay(from, to);
    SceneRay& r = (*rays)[i];
    r.from[0] = from[0];
    r.from[1] = r.to[1] = 0.0;
    r.from[2] = from[1];
    r.to[0] = from[0] + f * (to[0] - from[0]);
    r.to[2] = from[1] + f * (to[1] - from[1]);
  }
}

std::vector<double> BipedalWalkerTask::getState() const {
  std::vector<double> s(kStateHeader);
  s[0] = kStateTag;
  s[1] = hardcore_ ? 1.0 : 0.0;
  s[2] = static_cast<double>(seed_ >> 32);
  s[3] = static_cast<double>(seed_ & 0xffffffffULL);
  s[4] = static_cast<double>(episodeStep());
  fingerprint(episode_->hull, s.data() + 5);
  s.insert(s.end(), actions_.begin(), actions_.end());
  return s;
}

bool BipedalWalkerTask::setState(const std::vector<double>& s, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = "task state for '" + spec_.name + "': " + why;
    return false;
  };
  auto isWord = [](double v) { return v >= 0 && v < 4294967296.0 && v == std::floor(v); };
  if (s.size() < kStateHeader) {
    return fail("has " + std::to_string(s.size()) + " values, needs at least " +
                std::to_string(kStateHeader));
  }
  for (size_t i = 0; i < s.size(); ++i)
    if (!std::isfinite(s[i])) return fail("value " + std::to_string(i) + " is not finite");
  if (s[0] != kStateTag) return fail("is not a bipedal walker state (wrong first value)");
  if (s[1] != 0.0 && s[1] != 1.0) return fail("value 1 (hardcore) is neither 0 nor 1");
  if ((s[1] == 1.0) != hardcore_) {
    return fail(std::string("is of ") +
                (s[1] == 1.0 ? "bipedal_walker_hardcore" : "bipedal_walker"));
  }
  if (!isWord(s[2]) || !isWord(s[3])) return fail("the seed is not two 32-bit words");
  if (!isWord(s[4])) return fail("the step count is not a non-negative integer");
  const size_t steps = static_cast<size_t>(s[4]);
  const size_t want = kStateHeader + kActDim * steps;
  if (s.size() != want) {
    return fail("has " + std::to_string(s.size()) + " values, its " + std::to_string(steps) +
                " steps need " + std::to_string(want));
  }
  // Replay into a new episode; the current one stays if the replay does not arrive where the
  // state says it should.
  std::unique_ptr<Episode> current = std::move(episode_);
  std::vector<double> currentActions = std::move(actions_);
  const uint64_t currentSeed = seed_;
  buildEpisode((static_cast<uint64_t>(s[2]) << 32) | static_cast<uint64_t>(s[3]));
  double shaping = 0.0, torque = 0.0;
  bool fell = false, finished = false;
  for (size_t k = 0; k < steps; ++k) {
    const double* a = s.data() + kStateHeader + kActDim * k;
    advance(a, &shaping, &torque, &fell, &finished);
    actions_.insert(actions_.end(), a, a + kActDim);
  }
  double reached[kFingerprint];
  fingerprint(episode_->hull, reached);
  if (!std::equal(reached, reached + kFingerprint, s.data() + 5)) {
    episode_ = std::move(current);
    actions_ = std::move(currentActions);
    seed_ = currentSeed;
    std::ostringstream why;
    why.precision(9);
    why << "replaying its " << steps << " actions puts the hull at (" << reached[0] << ", "
        << reached[1] << "), not at the recorded (" << s[5] << ", " << s[6]
        << "): the state was changed, or written by another build of Box2D or e2dc";
    return fail(why.str());
  }
  return true;
}

}  // namespace sim
}  // namespace e2dc
