// Tests of the weights file: a snapshot comes back as it was written (through memory and through
// a file), and a damaged file or payload is refused with a message naming the file and the fault.
#include "e2dc/rl/weights_file.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "e2dc/util/binary_io.h"
#include "e2dc/util/container_file.h"
#include "temp_folder.h"

namespace e2dc {
namespace rl {
namespace {

WeightSnapshot twoTensors() {
  WeightSnapshot s;
  s.version = 41;
  s.layout = {{"policy/base.weight", 2, 3, 0}, {"z1/head.bias", 1, 2, 6}};
  s.data = {0.5f, -1.f, 2.f, 3.25f, 0.f, -0.f, 7.f, 1e-30f};
  return s;
}

void expectSame(const WeightSnapshot& a, const WeightSnapshot& b) {
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.layout, b.layout);
  EXPECT_EQ(a.data, b.data);
}

// A container of the weights kind around a payload written by hand.
std::vector<char> weightsContainer(const ByteWriter& payload) {
  const ContainerKind kind{"E2DCWGHT", kWeightsFormatVersion, "weights file"};
  return encodeContainer(kind, payload.bytes().data(), payload.bytes().size());
}

std::string decodeError(const std::vector<char>& bytes) {
  WeightSnapshot s;
  std::string error;
  EXPECT_FALSE(decodeWeights(bytes.data(), bytes.size(), &s, &error));
  return error;
}

TEST(WeightsFile, ASnapshotComesBackAsItWasWritten) {
  const WeightSnapshot s = twoTensors();
  const std::vector<char> bytes = encodeWeights(s);
  WeightSnapshot back;
  std::string error;
  ASSERT_TRUE(decodeWeights(bytes.data(), bytes.size(), &back, &error)) << error;
  expectSame(back, s);
  const WeightSnapshot empty;
  const std::vector<char> none = encodeWeights(empty);
  ASSERT_TRUE(decodeWeights(none.data(), none.size(), &back, &error)) << error;
  expectSame(back, empty);
}

TEST(WeightsFile, ThroughAFile) {
  const testing::TempFolder folder("weights_file_test");
  ASSERT_FALSE(folder.path().empty());
  const std::string path = folder.path() + "/w.weights";
  std::string error;
  ASSERT_TRUE(saveWeightsFile(path, twoTensors(), &error)) << error;
  WeightSnapshot back;
  ASSERT_TRUE(loadWeightsFile(path, &back, &error)) << error;
  expectSame(back, twoTensors());
  EXPECT_FALSE(loadWeightsFile(folder.path() + "/none", &back, &error));
  EXPECT_EQ(error.rfind("weights file '" + folder.path() + "/none': cannot open", 0), 0u) << error;
  // Another kind of container (a checkpoint's magic) is not taken for weights.
  const ContainerKind other{"E2DCCKPT", 1, "checkpoint"};
  ASSERT_TRUE(writeFileAtomically(path, encodeContainer(other, "x", 1), &error)) << error;
  EXPECT_FALSE(loadWeightsFile(path, &back, &error));
  EXPECT_EQ(error, "weights file '" + path + "': not an e2dc weights file (bad magic)");
  expectSame(back, twoTensors());  // a refusal leaves the output as it was
}

TEST(WeightsFile, EachFaultOfThePayloadIsNamed) {
  ByteWriter header;
  header.put<uint64_t>(1);
  EXPECT_EQ(decodeError(weightsContainer(header)), "corrupt: truncated header");

  ByteWriter many;
  many.put<uint64_t>(1);
  many.put<uint64_t>(uint64_t(1) << 20);
  EXPECT_EQ(decodeError(weightsContainer(many)), "corrupt: implausible tensor count");

  ByteWriter layout;
  layout.put<uint64_t>(1);
  layout.put<uint64_t>(1);
  layout.putString("policy/w");
  layout.put<int32_t>(2);
  EXPECT_EQ(decodeError(weightsContainer(layout)), "corrupt: truncated layout");

  WeightSnapshot negative = twoTensors();
  negative.layout[1].rows = -1;
  EXPECT_EQ(decodeError(encodeWeights(negative)), "corrupt: negative tensor shape");

  ByteWriter noData;
  noData.put<uint64_t>(1);
  noData.put<uint64_t>(0);
  noData.put<uint64_t>(1000);  // a data length with no data after it
  EXPECT_EQ(decodeError(weightsContainer(noData)), "corrupt: truncated data");

  ByteWriter trailing;
  trailing.put<uint64_t>(1);
  trailing.put<uint64_t>(0);
  trailing.putVector(std::vector<float>{1.f});
  trailing.put<uint8_t>(0);
  EXPECT_EQ(decodeError(weightsContainer(trailing)), "corrupt: trailing bytes after the data");

  std::vector<char> flipped = encodeWeights(twoTensors());
  flipped.back() ^= 1;
  EXPECT_EQ(decodeError(flipped), "corrupt: checksum mismatch");
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
