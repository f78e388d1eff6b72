#include "e2dc/sim/bipedal_terrain.h"

namespace e2dc {
namespace sim {

namespace {

using namespace bipedal;

// numpy's Generator.integers(lo, hi): uniform in [lo, hi).
int integers(Rng& rng, int lo, int hi) {
  return lo + static_cast<int>(rng.below(hi - lo));
}

double sign(double v) {
  return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0);
}

void addPolygon(BipedalTerrain* t, TerrainPolygon::Kind kind, int index,
                std::array<std::array<double, 2>, 4> vertices) {
  t->polygons.push_back(TerrainPolygon{kind, index, vertices});
}

}  // namespace

BipedalTerrain generateBipedalTerrain(bool hardcore, Rng& rng) {
  enum State { kGrass, kStump, kStairs, kPit, kStates };
  BipedalTerrain t;
  t.x.reserve(kTerrainLength);
  t.y.reserve(kTerrainLength);
  int state = kGrass;
  double velocity = 0.0;
  double y = kTerrainHeight;
  int counter = kTerrainStartpad;
  bool oneshot = false;
  int stairSteps = 0, stairWidth = 0, stairHeight = 0;
  double originalY = 0.0;
  const double ts = kTerrainStep;
  for (int i = 0; i < kTerrainLength; ++i) {
    const double x = i * ts;
    t.x.push_back(x);
    if (state == kGrass && !oneshot) {
      velocity = 0.8 * velocity + 0.01 * sign(kTerrainHeight - y);
      if (i > kTerrainStartpad) velocity += rng.uniform(-1.0, 1.0) / kScale;
      y += velocity;
    } else if (state == kPit && oneshot) {
      // Two walls 4 steps deep, counter steps apart; the ground between them drops.
      counter = integers(rng, 3, 5);
      const std::array<std::array<double, 2>, 4> wall = {
          {{x, y}, {x + ts, y}, {x + ts, y - 4 * ts}, {x, y - 4 * ts}}};
      addPolygon(&t, TerrainPolygon::kPitWall, i, wall);
      std::array<std::array<double, 2>, 4> far = wall;
      for (auto& p : far) p[0] += ts * counter;
      addPolygon(&t, TerrainPolygon::kPitWall, i, far);
      counter += 2;
      originalY = y;
    } else if (state == kPit && !oneshot) {
      y = originalY;
      if (counter > 1) y -= 4 * ts;
    } else if (state == kStump && oneshot) {
      counter = integers(rng, 1, 3);
      const double side = counter * ts;
      addPolygon(&t, TerrainPolygon::kStump, i,
                 {{{x, y}, {x + side, y}, {x + side, y + side}, {x, y + side}}});
    } else if (state == kStairs && oneshot) {
      stairHeight = rng.uniform() > 0.5 ? 1 : -1;
      stairWidth = integers(rng, 4, 5);
      stairSteps = integers(rng, 3, 5);
      originalY = y;
      for (int s = 0; s < stairSteps; ++s) {
        const double x0 = x + (s * stairWidth) * ts, x1 = x + ((1 + s) * stairWidth) * ts;
        const double top = y + (s * stairHeight) * ts, bottom = y + (-1 + s * stairHeight) * ts;
        addPolygon(&t, TerrainPolygon::kStair, i,
                   {{{x0, top}, {x1, top}, {x1, bottom}, {x0, bottom}}});
      }
      counter = stairSteps * stairWidth;
    } else if (state == kStairs && !oneshot) {
      const int s = stairSteps * stairWidth - counter - stairHeight;
      const double n = static_cast<double>(s) / stairWidth;
      y = originalY + (n * stairHeight) * ts;
    }
    oneshot = false;
    t.y.push_back(y);
    --counter;
    if (counter == 0) {
      counter = integers(rng, kTerrainGrass / 2, kTerrainGrass);
      state = state == kGrass && hardcore ? integers(rng, 1, kStates) : kGrass;
      oneshot = true;
    }
  }
  return t;
}

}  // namespace sim
}  // namespace e2dc
