// Checks of a tensor's initial values by name: drawn from U(+-bound) (inside it, and reaching near
// its edge, so a smaller bound fails too) or all equal to a constant.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "e2dc/nn/param_set.h"

namespace e2dc {
namespace testing {

template <class T>
const nn::TensorInfo& tensorNamed(const nn::ParamSet<T>& p, const std::string& name) {
  for (const auto& t : p.layout())
    if (t.name == name) return t;
  ADD_FAILURE() << "no tensor " << name;
  return p.layout().front();
}

template <class T>
void expectUniformInit(const nn::ParamSet<T>& p, const std::string& name, double bound) {
  const nn::TensorInfo& t = tensorNamed(p, name);
  double maxAbs = 0;
  for (size_t i = 0; i < t.size(); ++i)
    maxAbs = std::max(maxAbs, std::abs(double(p.value(t.offset)[i])));
  EXPECT_LE(maxAbs, bound) << name;
  // The largest of n uniform draws is below 0.8 * bound with probability 0.8^n.
  if (t.size() >= 40) EXPECT_GT(maxAbs, 0.8 * bound) << name << ": drawn from a smaller range";
}

template <class T>
void expectConstantInit(const nn::ParamSet<T>& p, const std::string& name, double value) {
  const nn::TensorInfo& t = tensorNamed(p, name);
  for (size_t i = 0; i < t.size(); ++i)
    ASSERT_EQ(double(p.value(t.offset)[i]), double(T(value))) << name;
}

}  // namespace testing
}  // namespace e2dc
