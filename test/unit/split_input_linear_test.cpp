#include "e2dc/nn/split_input_linear.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "e2dc/util/rng.h"

namespace e2dc {
namespace nn {
namespace {

template <class T>
void fill(std::vector<T>* x, Rng& rng) {
  for (auto& v : *x) v = static_cast<T>(rng.uniform(-1, 1));
}

// Rows [prefix_r, suffix_(r*repeats+k)] written out, as layer.forward() would take them.
template <class T>
std::vector<T> concatenated(const std::vector<T>& prefix, const std::vector<T>& suffix, int rows,
                            int repeats, int p, int s) {
  std::vector<T> x(static_cast<size_t>(rows) * repeats * (p + s));
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < repeats; ++k) {
      T* xr = x.data() + (static_cast<size_t>(r) * repeats + k) * (p + s);
      std::copy(prefix.begin() + r * p, prefix.begin() + (r + 1) * p, xr);
      const size_t j = static_cast<size_t>(r) * repeats + k;
      std::copy(suffix.begin() + j * s, suffix.begin() + (j + 1) * s, xr + p);
    }
  return x;
}

// The split layer against the layer itself on the written-out rows; tol relative to the largest
// output.
template <class T>
void expectSameAsLayer(int p, int s, int out, int rows, int repeats, Precision precision,
                       double tol) {
  ParamSet<T> ps;
  Linear<T> layer(&ps, "l", p + s, out);
  ps.finalize();
  ps.setPrecision(precision);
  Rng rng(17);
  layer.initDefault(rng);
  SplitInputLinear<T> split(&ps, &layer, p, rows);
  split.prepare(rows, repeats);
  std::vector<T> prefix(static_cast<size_t>(rows) * p),
      suffix(static_cast<size_t>(rows) * repeats * s);
  fill(&prefix, rng);
  fill(&suffix, rng);
  const std::vector<T> x = concatenated(prefix, suffix, rows, repeats, p, s);
  std::vector<T> want(static_cast<size_t>(rows) * repeats * out), got(want.size());
  layer.forward(x.data(), rows * repeats, want.data());
  split.forward(prefix.data(), suffix.data(), rows, repeats, got.data());
  double scale = 0, worst = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    scale = std::max(scale, std::fabs(static_cast<double>(want[i])));
    worst = std::max(worst, std::fabs(static_cast<double>(got[i]) - want[i]));
  }
  ASSERT_GT(scale, 0.1);
  EXPECT_LE(worst, tol * scale) << "largest difference " << worst << " of " << scale;
}

TEST(SplitInputLinear, DoubleMatchesTheLayerOnRepeatedRows) {
  expectSameAsLayer<double>(5, 3, 7, 4, 3, Precision::kFloat, 1e-14);
}

// Widths and rows that put both products on oneDNN (prefix) and Eigen (a narrow suffix).
TEST(SplitInputLinear, FloatMatchesTheLayerOnRepeatedRows) {
  expectSameAsLayer<float>(40, 6, 32, 48, 4, Precision::kFloat, 1e-5);
  expectSameAsLayer<float>(40, 20, 32, 48, 4, Precision::kFloat, 1e-5);
}

// In bfloat16 each operand is rounded as the layer rounds it; only the f32 sums' order differs.
TEST(SplitInputLinear, Bfloat16MatchesTheLayerOnRepeatedRows) {
  expectSameAsLayer<float>(40, 20, 32, 48, 4, Precision::kBfloat16, 1e-5);
}

TEST(SplitInputLinear, OneRepeatIsTheLayer) {
  expectSameAsLayer<double>(5, 3, 7, 6, 1, Precision::kFloat, 1e-14);
}

// The layer's weights are read at each call: a changed layer gives changed outputs.
TEST(SplitInputLinear, FollowsTheLayersWeights) {
  ParamSet<double> ps;
  Linear<double> layer(&ps, "l", 3, 2);
  ps.finalize();
  SplitInputLinear<double> split(&ps, &layer, 2, 1);
  const double prefix[] = {1, 2}, suffix[] = {3};
  double y[2];
  std::fill(layer.weight(), layer.weight() + 6, 1.0);
  layer.setBias(0.5);
  split.forward(prefix, suffix, 1, 1, y);
  EXPECT_DOUBLE_EQ(y[0], 6.5);
  layer.weight()[2] = -1;  // row 0's suffix weight
  split.forward(prefix, suffix, 1, 1, y);
  EXPECT_DOUBLE_EQ(y[0], 0.5);
  EXPECT_DOUBLE_EQ(y[1], 6.5);
}

TEST(SplitInputLinear, RefusesBadSplitsAndRowCounts) {
  ParamSet<double> ps;
  Linear<double> layer(&ps, "l", 3, 2);
  ps.finalize();
  EXPECT_THROW(SplitInputLinear<double>(&ps, &layer, 0, 4), std::invalid_argument);
  EXPECT_THROW(SplitInputLinear<double>(&ps, &layer, 3, 4), std::invalid_argument);
  SplitInputLinear<double> split(&ps, &layer, 2, 4);
  std::vector<double> prefix(10), suffix(10), y(20);
  EXPECT_THROW(split.forward(prefix.data(), suffix.data(), 5, 1, y.data()), std::out_of_range);
  EXPECT_THROW(split.forward(prefix.data(), suffix.data(), 0, 1, y.data()), std::out_of_range);
  EXPECT_THROW(split.forward(prefix.data(), suffix.data(), 1, 0, y.data()), std::out_of_range);
}

}  // namespace
}  // namespace nn
}  // namespace e2dc
