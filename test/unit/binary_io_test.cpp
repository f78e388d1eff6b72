// Tests of the bounds-checked byte reader and writer, empty arrays included: reading one must not
// pass an empty vector's null data() to memcpy, which UBSan reports as undefined behaviour
// (fuzz/weights_fuzzer's input: a weights file with no tensors; the fuzz build checks it with
// UBSan).
#include "e2dc/util/binary_io.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace e2dc {
namespace {

TEST(BinaryIo, EmptyArraysVectorsAndStringsRoundTrip) {
  ByteWriter w;
  const std::vector<float> none;
  w.putVector(none);
  w.putArray(static_cast<const double*>(nullptr), 0);
  w.putString("");
  w.put<uint32_t>(7);
  ByteReader r(w.bytes().data(), w.bytes().size());
  std::vector<float> v = {1.0f};
  ASSERT_TRUE(r.getVector(&v, 10));
  EXPECT_TRUE(v.empty());
  ASSERT_TRUE(r.getArray(static_cast<double*>(nullptr), 0));
  std::string s = "x";
  ASSERT_TRUE(r.getString(&s, 10));
  EXPECT_TRUE(s.empty());
  uint32_t tail = 0;
  ASSERT_TRUE(r.get(&tail));
  EXPECT_EQ(tail, 7u);
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(BinaryIo, RefusesTruncatedOverLimitAndWrongLength) {
  ByteWriter w;
  const std::vector<float> three = {1, 2, 3};
  w.putVector(three);
  const std::vector<char>& b = w.bytes();
  std::vector<float> v;
  {
    ByteReader r(b.data(), b.size() - 1);
    EXPECT_FALSE(r.getVector(&v, 10));
    EXPECT_FALSE(r.ok());
  }
  {
    ByteReader r(b.data(), b.size());
    EXPECT_FALSE(r.getVector(&v, 2));
  }
  {
    ByteReader r(b.data(), b.size());
    float out[4];
    EXPECT_FALSE(r.getArray(out, 4));
  }
  {
    ByteReader r(b.data(), b.size());
    ASSERT_TRUE(r.getVector(&v, 3));
    EXPECT_EQ(v, three);
  }
}

}  // namespace
}  // namespace e2dc
