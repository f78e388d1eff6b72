#include "e2dc/nn/linear.h"

#include <gtest/gtest.h>

#include <vector>

#include "gradient_check.h"

namespace e2dc {
namespace nn {
namespace {

using e2dc::testing::checkGradient;
using e2dc::testing::fillUniform;

TEST(Linear, ForwardIsXWtPlusB) {
  ParamSet<double> ps;
  Linear<double> l(&ps, "l", 2, 3);
  ps.finalize();
  // W (3 x 2) row-major, b (3).
  const double w[] = {1, 2, 3, 4, 5, 6}, b[] = {0.5, -1, 2};
  std::copy(w, w + 6, l.weight());
  std::copy(b, b + 3, l.bias());
  const double x[] = {1, -1, 2, 0.5};  // two rows
  double y[6];
  l.forward(x, 2, y);
  const double want[] = {1 - 2 + 0.5, 3 - 4 - 1, 5 - 6 + 2, 2 + 1 + 0.5, 6 + 2 - 1, 10 + 3 + 2};
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(y[i], want[i]) << i;
}

TEST(Linear, GradientsMatchFiniteDifferences) {
  const int in = 5, out = 4, rows = 7;
  ParamSet<double> ps;
  Linear<double> l(&ps, "l", in, out);
  ps.finalize();
  Rng rng(11);
  l.initDefault(rng);
  std::vector<double> x(rows * in), r(rows * out), y(rows * out), dx(rows * in);
  fillUniform(x.data(), x.size(), rng);
  fillUniform(r.data(), r.size(), rng);
  auto loss = [&]() {
    l.forward(x.data(), rows, y.data());
    double s = 0;
    for (size_t i = 0; i < y.size(); ++i) s += y[i] * r[i];
    return s;
  };
  loss();
  ps.zeroGrad();
  l.backward(x.data(), r.data(), rows, dx.data(), true);
  auto gp = checkGradient(ps.value(), ps.grad(), ps.size(), loss, 1000, rng);
  EXPECT_GRADIENT_OK(gp, "Linear parameters");
  auto gx = checkGradient(x.data(), dx.data(), x.size(), loss, 1000, rng);
  EXPECT_GRADIENT_OK(gx, "Linear input");
}

TEST(Linear, BackwardAccumulatesParameterGradients) {
  ParamSet<double> ps;
  Linear<double> l(&ps, "l", 3, 2);
  ps.finalize();
  Rng rng(3);
  l.initDefault(rng);
  std::vector<double> x(6), dy(4);
  fillUniform(x.data(), 6, rng);
  fillUniform(dy.data(), 4, rng);
  ps.zeroGrad();
  l.backward(x.data(), dy.data(), 2, nullptr, true);
  std::vector<double> once(ps.grad(), ps.grad() + ps.size());
  l.backward(x.data(), dy.data(), 2, nullptr, true);
  for (size_t i = 0; i < ps.size(); ++i) EXPECT_DOUBLE_EQ(ps.grad()[i], 2 * once[i]);
}

}  // namespace
}  // namespace nn
}  // namespace e2dc
