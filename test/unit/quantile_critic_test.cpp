#include "e2dc/rl/quantile_critic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "gradient_check.h"

namespace e2dc {
namespace rl {
namespace {

using e2dc::testing::checkGradient;
using e2dc::testing::fillUniform;

struct CriticFixture {
  int obs = 3, act = 2, H = 8, E = 6, nBase = 4, nFrac = 5;
  QuantileCritic<double> critic{obs, act, H, E, nBase, nBase* nFrac};
  std::vector<double> sa, tau, out, r, dSa;
  Rng rng{31};
  // tileRows < 0 keeps the critic's default tiles (one tile at these sizes).
  explicit CriticFixture(int tileRows = -1) {
    if (tileRows >= 0) critic.setTileRows(tileRows);
    critic.init(rng);
    // Move LayerNorm gains and offsets off their initial 1/0 so every parameter's role is tested.
    for (size_t i = 0; i < critic.params().size(); ++i)
      critic.params().value()[i] += rng.uniform(-0.2, 0.2);
    sa.resize(nBase * (obs + act));
    tau.resize(nBase * nFrac);
    out.resize(nBase * nFrac);
    r.resize(nBase * nFrac);
    dSa.resize(sa.size());
    fillUniform(sa.data(), sa.size(), rng);
    for (auto& t : tau) t = rng.uniform();
    fillUniform(r.data(), r.size(), rng);
  }
  double loss() {
    critic.forward(sa.data(), tau.data(), nBase, nFrac, out.data());
    double s = 0;
    for (size_t i = 0; i < out.size(); ++i) s += out[i] * r[i];
    return s;
  }
};

// The backward's parameter and input gradients against finite differences of the loss.
void expectGradientsMatch(CriticFixture& f, const std::string& what) {
  f.loss();
  f.critic.params().zeroGrad();
  f.critic.backward(f.r.data(), true, f.dSa.data());
  auto loss = [&]() { return f.loss(); };
  EXPECT_GRADIENT_OK(checkGradient(f.critic.params().value(), f.critic.params().grad(),
                                   f.critic.params().size(), loss, 1500, f.rng),
                     what + " parameters");
  EXPECT_GRADIENT_OK(checkGradient(f.sa.data(), f.dSa.data(), f.sa.size(), loss, 500, f.rng),
                     what + " input");
}

TEST(QuantileCritic, EndToEndGradientsMatchFiniteDifferences) {
  CriticFixture f;
  expectGradientsMatch(f, "quantile critic");
}

// Tiles of 3 base rows: a full tile and a shorter last one.
constexpr int kThreeBaseRows = 15;

TEST(QuantileCritic, TiledGradientsMatchFiniteDifferences) {
  CriticFixture f(kThreeBaseRows);
  expectGradientsMatch(f, "tiled quantile critic");
}

TEST(QuantileCritic, TiledAndUntiledPassesAgreeToRounding) {
  CriticFixture whole(0), tiled(kThreeBaseRows), single(1);  // single: one base row per tile
  for (CriticFixture* f : {&whole, &tiled, &single}) {
    f->loss();
    f->critic.params().zeroGrad();
    f->critic.backward(f->r.data(), true, f->dSa.data());
  }
  for (CriticFixture* f : {&tiled, &single}) {
    for (size_t i = 0; i < whole.out.size(); ++i) EXPECT_NEAR(f->out[i], whole.out[i], 1e-13);
    for (size_t i = 0; i < whole.dSa.size(); ++i) EXPECT_NEAR(f->dSa[i], whole.dSa[i], 1e-13);
    for (size_t i = 0; i < whole.critic.params().size(); ++i)
      EXPECT_NEAR(f->critic.params().grad()[i], whole.critic.params().grad()[i], 1e-12);
  }
}

// In bfloat16, tiles of 64 rows run the merge product on oneDNN in bf16 and a last tile of 16 rows
// (below its 32-row minimum) in f32: each tile's backward must take its own forward's operand.
// Against one pass, the gradients differ by bf16 rounding only.
TEST(QuantileCritic, Bfloat16TilesOfBothKindsMatchOnePass) {
  const int obs = 3, act = 2, H = 32, E = 8, nBase = 5, nFrac = 16, rows = nBase * nFrac;
  QuantileCritic<float> whole(obs, act, H, E, nBase, rows), tiled(obs, act, H, E, nBase, rows);
  whole.setTileRows(0);
  tiled.setTileRows(4 * nFrac);
  Rng rng(41);
  whole.init(rng);
  tiled.params().copyFrom(whole.params());
  std::vector<float> sa(nBase * (obs + act)), tau(rows), dOut(rows), out(rows), dSa(sa.size());
  for (auto& v : sa) v = static_cast<float>(rng.uniform(-1, 1));
  for (auto& v : tau) v = static_cast<float>(rng.uniform());
  for (auto& v : dOut) v = static_cast<float>(rng.uniform(-1, 1));
  std::vector<std::vector<float>> grads;
  for (QuantileCritic<float>* c : {&whole, &tiled}) {
    c->params().setPrecision(nn::Precision::kBfloat16);
    c->forward(sa.data(), tau.data(), nBase, nFrac, out.data());
    c->params().zeroGrad();
    c->backward(dOut.data(), true, dSa.data());
    grads.emplace_back(c->params().grad(), c->params().grad() + c->params().size());
  }
  double scale = 0, worst = 0;
  for (size_t i = 0; i < grads[0].size(); ++i) {
    scale = std::max(scale, static_cast<double>(std::fabs(grads[0][i])));
    worst = std::max(worst, static_cast<double>(std::fabs(grads[0][i] - grads[1][i])));
  }
  EXPECT_LT(worst, 0.05 * scale) << "largest difference " << worst << " of " << scale;
}

TEST(QuantileCritic, EvaluateGivesForwardsValuesAndNoBackward) {
  CriticFixture f(kThreeBaseRows);
  f.loss();
  std::vector<double> values(f.out.size());
  f.critic.evaluate(f.sa.data(), f.tau.data(), f.nBase, f.nFrac, values.data());
  for (size_t i = 0; i < values.size(); ++i) EXPECT_EQ(values[i], f.out[i]);
  EXPECT_THROW(f.critic.backward(f.r.data(), true, f.dSa.data()), std::logic_error);
}

// The target's rows: each state with `repeats` actions, its part of the first layer once per state.
TEST(QuantileCritic, EvaluateRepeatedMatchesEvaluateOnWrittenOutRows) {
  const int obs = 3, act = 2, H = 8, E = 6, nObs = 3, repeats = 4, nFrac = 5;
  const int nBase = nObs * repeats, D = obs + act;
  for (int tileRows : {0, kThreeBaseRows}) {
    QuantileCritic<double> critic(obs, act, H, E, nBase, nBase * nFrac);
    critic.setTileRows(tileRows);
    Rng rng(37);
    critic.init(rng);
    for (size_t i = 0; i < critic.params().size(); ++i)
      critic.params().value()[i] += rng.uniform(-0.2, 0.2);
    critic.prepareRepeated(nObs, repeats);
    std::vector<double> o(nObs * obs), a(nBase * act), sa(nBase * D), tau(nBase * nFrac);
    fillUniform(o.data(), o.size(), rng);
    fillUniform(a.data(), a.size(), rng);
    for (auto& t : tau) t = rng.uniform();
    for (int r = 0; r < nBase; ++r) {
      std::copy(o.begin() + (r / repeats) * obs, o.begin() + (r / repeats + 1) * obs,
                sa.begin() + r * D);
      std::copy(a.begin() + r * act, a.begin() + (r + 1) * act, sa.begin() + r * D + obs);
    }
    std::vector<double> want(nBase * nFrac), got(want.size()), dOut(want.size(), 1.0),
        dSa(sa.size());
    critic.evaluate(sa.data(), tau.data(), nBase, nFrac, want.data());
    critic.evaluateRepeated(o.data(), a.data(), nObs, repeats, tau.data(), nFrac, got.data());
    for (size_t i = 0; i < want.size(); ++i)
      EXPECT_NEAR(got[i], want[i], 1e-13) << "tile rows " << tileRows << ", value " << i;
    EXPECT_THROW(critic.backward(dOut.data(), true, dSa.data()), std::logic_error);
    EXPECT_THROW(critic.evaluateRepeated(o.data(), a.data(), nObs, repeats + 1, tau.data(), nFrac,
                                         got.data()),
                 std::out_of_range);
  }
}

TEST(QuantileCritic, InputGradientAloneMatchesFullBackward) {
  CriticFixture f;
  f.loss();
  f.critic.params().zeroGrad();
  f.critic.backward(f.r.data(), true, f.dSa.data());
  std::vector<double> full = f.dSa;
  f.loss();
  f.critic.params().zeroGrad();
  std::fill(f.dSa.begin(), f.dSa.end(), 0.0);
  f.critic.backward(f.r.data(), false, f.dSa.data());
  for (size_t i = 0; i < full.size(); ++i) EXPECT_DOUBLE_EQ(f.dSa[i], full[i]);
  for (size_t i = 0; i < f.critic.params().size(); ++i)
    ASSERT_EQ(f.critic.params().grad()[i], 0.0) << "no parameter gradient was asked for";
}

class SharedEmbedding : public ::testing::TestWithParam<int> {};

TEST_P(SharedEmbedding, EqualsPerRowForward) {
  CriticFixture f(GetParam());
  // The same fractions for every base row, once per row and once as a shared embedding.
  std::vector<double> fr(f.nFrac);
  for (int n = 0; n < f.nFrac; ++n) fr[n] = (n + 0.5) / f.nFrac;
  for (int b = 0; b < f.nBase; ++b)
    for (int n = 0; n < f.nFrac; ++n) f.tau[b * f.nFrac + n] = fr[n];
  f.loss();
  std::vector<double> direct = f.out, emb(f.nFrac * f.H), shared(f.out.size());
  f.critic.embedFractions(fr.data(), f.nFrac, emb.data());
  f.critic.forwardWithEmbedding(f.sa.data(), emb.data(), f.nBase, f.nFrac, shared.data());
  for (size_t i = 0; i < direct.size(); ++i) EXPECT_NEAR(shared[i], direct[i], 1e-12);
}

INSTANTIATE_TEST_SUITE_P(TileRows, SharedEmbedding, ::testing::Values(-1, 0, kThreeBaseRows));

TEST(QuantileCritic, RefusesRowsBeyondItsWorkspace) {
  CriticFixture f;
  std::vector<double> big((f.nBase + 1) * (f.obs + f.act)), tau((f.nBase + 1) * f.nFrac),
      out(tau.size());
  EXPECT_THROW(f.critic.forward(big.data(), tau.data(), f.nBase + 1, f.nFrac, out.data()),
               std::out_of_range);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
