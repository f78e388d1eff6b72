// The terrain of Gymnasium's BipedalWalker-v3, as data: the ground line (TERRAIN_LENGTH points)
// and, in hardcore, the obstacle polygons (stumps, pit walls, stair steps). Drawn from an Rng in
// the order Gymnasium's generator draws; no physics engine here (the task builds its bodies).
// Lengths are in Box2D units (pixels / SCALE).
#pragma once

#include <array>
#include <vector>

#include "e2dc/util/rng.h"

namespace e2dc {
namespace sim {

namespace bipedal {

constexpr double kScale = 30.0;                      // pixels per Box2D unit
constexpr double kTerrainStep = 14 / kScale;         // spacing of the ground points
constexpr int kTerrainLength = 200;                  // ground points
constexpr double kTerrainHeight = 400 / kScale / 4;  // VIEWPORT_H / SCALE / 4
constexpr int kTerrainGrass = 10;                    // grass stretches last 5..9 points
constexpr int kTerrainStartpad = 20;                 // flat points at the start
constexpr double kFriction = 2.5;                    // of every ground body

}  // namespace bipedal

struct TerrainPolygon {
  enum Kind { kStump, kPitWall, kStair };
  Kind kind;
  int index;                                      // the ground point where the obstacle starts
  std::array<std::array<double, 2>, 4> vertices;  // (x, y), in Gymnasium's order
};

struct BipedalTerrain {
  std::vector<double> x, y;              // kTerrainLength ground points; edges join neighbours
  std::vector<TerrainPolygon> polygons;  // in creation order (always empty unless hardcore)
};

// Gymnasium's _generate_terrain: grass everywhere (a damped random walk around kTerrainHeight,
// flat over the first kTerrainStartpad points), and in hardcore a stump, stairs or a pit after
// each grass stretch. Draws from rng as numpy's uniform(-1, 1), integers(lo, hi) and random()
// would (with e2dc's generator, so the values differ from numpy's for the same seed).
BipedalTerrain generateBipedalTerrain(bool hardcore, Rng& rng);

}  // namespace sim
}  // namespace e2dc
