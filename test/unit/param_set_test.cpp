// Tests of the flat parameter buffer: layout, copies, Polyak averaging and finiteness.
#include "e2dc/nn/param_set.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace e2dc {
namespace nn {
namespace {

template <class T>
void declareABC(ParamSet<T>* s) {
  EXPECT_EQ(s->add("a.weight", 2, 3), 0u);
  EXPECT_EQ(s->add("a.bias", 1, 4), 6u);
  EXPECT_EQ(s->add("c", 3, 1), 10u);
  s->finalize();
}

TEST(ParamSet, LayoutOffsetsAndSizes) {
  ParamSet<double> s;
  EXPECT_FALSE(s.finalized());
  declareABC(&s);
  EXPECT_TRUE(s.finalized());
  EXPECT_EQ(s.size(), 13u);  // 6 + 4 + 3
  ASSERT_EQ(s.layout().size(), 3u);
  EXPECT_EQ(s.layout()[0].name, "a.weight");
  EXPECT_EQ(s.layout()[0].rows, 2);
  EXPECT_EQ(s.layout()[0].cols, 3);
  EXPECT_EQ(s.layout()[0].offset, 0u);
  EXPECT_EQ(s.layout()[0].size(), 6u);
  EXPECT_EQ(s.layout()[1].name, "a.bias");
  EXPECT_EQ(s.layout()[1].offset, 6u);
  EXPECT_EQ(s.layout()[1].size(), 4u);
  EXPECT_EQ(s.layout()[2].name, "c");
  EXPECT_EQ(s.layout()[2].offset, 10u);
  EXPECT_EQ(s.layout()[2].size(), 3u);
  // Buffers are zeroed and offsets address into them.
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s.value()[i], 0.0);
    EXPECT_EQ(s.grad()[i], 0.0);
  }
  EXPECT_EQ(s.value(10), s.value() + 10);
  EXPECT_EQ(s.grad(6), s.grad() + 6);
}

TEST(ParamSet, AddRefusesEmptyTensorsAndLateDeclarations) {
  ParamSet<float> s;
  EXPECT_THROW(s.add("empty", 0, 3), std::invalid_argument);
  EXPECT_THROW(s.add("negative", 2, -1), std::invalid_argument);
  s.add("ok", 1, 1);
  s.finalize();
  EXPECT_THROW(s.add("late", 1, 1), std::logic_error);
  EXPECT_EQ(s.size(), 1u);
}

TEST(ParamSet, ZeroGrad) {
  ParamSet<float> s;
  declareABC(&s);
  for (size_t i = 0; i < s.size(); ++i) {
    s.grad()[i] = 1.5f;
    s.value()[i] = 2.f;
  }
  s.zeroGrad();
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s.grad()[i], 0.f);
    EXPECT_EQ(s.value()[i], 2.f);
  }
}

TEST(ParamSet, SoftUpdateElementwise) {
  ParamSet<double> target, online;
  declareABC(&target);
  declareABC(&online);
  for (size_t i = 0; i < 13; ++i) {
    target.value()[i] = static_cast<double>(i);  // 0, 1, ..., 12
    online.value()[i] = 100.0 - 8.0 * i;         // 100, 92, ..., 4
  }
  target.softUpdateFrom(online, 0.25);
  // theta_bar <- 0.75 theta_bar + 0.25 theta, e.g. element 0: 0.75*0 + 0.25*100 = 25,
  // element 3: 0.75*3 + 0.25*76 = 21.25, element 12: 0.75*12 + 0.25*4 = 10.
  EXPECT_DOUBLE_EQ(target.value()[0], 25.0);
  EXPECT_DOUBLE_EQ(target.value()[3], 21.25);
  EXPECT_DOUBLE_EQ(target.value()[12], 10.0);
  for (size_t i = 0; i < 13; ++i) {
    EXPECT_DOUBLE_EQ(target.value()[i], 0.75 * i + 0.25 * (100.0 - 8.0 * i)) << i;
    EXPECT_DOUBLE_EQ(online.value()[i], 100.0 - 8.0 * i) << "source changed at " << i;
  }
  // tau = 1 copies; the paper's 0.005: 0.995 * 10 + 0.005 * 4 = 9.97 at element 12.
  ParamSet<double> t2;
  declareABC(&t2);
  t2.value()[12] = 10.0;
  t2.softUpdateFrom(online, 0.005);
  EXPECT_NEAR(t2.value()[12], 9.97, 1e-12);
  t2.softUpdateFrom(online, 1.0);
  for (size_t i = 0; i < 13; ++i) EXPECT_DOUBLE_EQ(t2.value()[i], online.value()[i]);
}

TEST(ParamSet, SoftUpdateFloat) {
  ParamSet<float> target, online;
  declareABC(&target);
  declareABC(&online);
  for (size_t i = 0; i < 13; ++i) {
    target.value()[i] = 1.f;
    online.value()[i] = -1.f;
  }
  target.softUpdateFrom(online, 0.1f);
  for (size_t i = 0; i < 13; ++i) EXPECT_FLOAT_EQ(target.value()[i], 0.8f);  // 0.9 - 0.1
}

TEST(ParamSet, CopyFrom) {
  ParamSet<double> a, b;
  declareABC(&a);
  declareABC(&b);
  for (size_t i = 0; i < 13; ++i) {
    a.value()[i] = 3.0 * i - 1.0;
    b.grad()[i] = 7.0;
  }
  b.copyFrom(a);
  for (size_t i = 0; i < 13; ++i) {
    EXPECT_EQ(b.value()[i], 3.0 * i - 1.0);
    EXPECT_EQ(b.grad()[i], 7.0) << "copyFrom copies values only";
  }
  // A copy, not an alias.
  a.value()[0] = 1000;
  EXPECT_EQ(b.value()[0], -1.0);
}

TEST(ParamSet, DifferentLayoutsAreRefused) {
  ParamSet<float> base;
  declareABC(&base);
  ParamSet<float> sameSet;
  declareABC(&sameSet);
  EXPECT_TRUE(base.sameLayout(sameSet));

  ParamSet<float> otherShape;  // same names and total size, different shape of the first tensor
  otherShape.add("a.weight", 3, 2);
  otherShape.add("a.bias", 1, 4);
  otherShape.add("c", 3, 1);
  otherShape.finalize();
  ParamSet<float> otherName;
  otherName.add("a.weight", 2, 3);
  otherName.add("b.bias", 1, 4);
  otherName.add("c", 3, 1);
  otherName.finalize();
  ParamSet<float> shorter;
  shorter.add("a.weight", 2, 3);
  shorter.add("a.bias", 1, 4);
  shorter.finalize();
  ParamSet<float> reordered;
  reordered.add("a.bias", 1, 4);
  reordered.add("a.weight", 2, 3);
  reordered.add("c", 3, 1);
  reordered.finalize();

  for (ParamSet<float>* other : {&otherShape, &otherName, &shorter, &reordered}) {
    for (size_t i = 0; i < other->size(); ++i) other->value()[i] = 9.f;
    for (size_t i = 0; i < base.size(); ++i) base.value()[i] = 1.f;
    EXPECT_FALSE(base.sameLayout(*other));
    EXPECT_FALSE(other->sameLayout(base));
    EXPECT_THROW(base.copyFrom(*other), std::invalid_argument);
    EXPECT_THROW(base.softUpdateFrom(*other, 0.5f), std::invalid_argument);
    for (size_t i = 0; i < base.size(); ++i) EXPECT_EQ(base.value()[i], 1.f);
    EXPECT_EQ(base.size(), 13u);
  }
}

TEST(ParamSet, AllFinite) {
  ParamSet<double> s;
  declareABC(&s);
  EXPECT_TRUE(s.allFinite());
  s.value()[12] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(s.allFinite());
  s.value()[12] = 0;
  s.value()[0] = -std::numeric_limits<double>::infinity();
  EXPECT_FALSE(s.allFinite());
  s.value()[0] = std::numeric_limits<double>::max();
  EXPECT_TRUE(s.allFinite());
  ParamSet<float> f;
  declareABC(&f);
  f.value()[7] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(f.allFinite());
}

}  // namespace
}  // namespace nn
}  // namespace e2dc
