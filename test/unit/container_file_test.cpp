// Tests of the container every e2dc file uses: what encode writes decodes back, each kind of damage
// is refused with its own message, an atomic write leaves no temporary behind, a streamed container
// is byte for byte the encoded one, and the file reader's limits.
#include "e2dc/util/container_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "temp_folder.h"

namespace e2dc {
namespace {

const ContainerKind kKind = {"E2DCTEST", 3, "test file"};

std::vector<char> payloadOf(const std::string& s) {
  return std::vector<char>(s.begin(), s.end());
}

std::string decodeError(const std::vector<char>& bytes, const ContainerKind& kind = kKind) {
  const char* payload = nullptr;
  size_t size = 0;
  std::string error;
  EXPECT_FALSE(decodeContainer(kind, bytes.data(), bytes.size(), &payload, &size, &error));
  return error;
}

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

class ContainerFileTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(dir_.empty()); }
  testing::TempFolder folder_{"container_file_test"};
  const std::string dir_ = folder_.path();
};

TEST(ContainerFile, WhatIsEncodedDecodesBack) {
  const std::vector<char> payload = payloadOf("twelve bytes");
  const std::vector<char> bytes = encodeContainer(kKind, payload.data(), payload.size());
  ASSERT_EQ(bytes.size(), kContainerHeaderBytes + payload.size());
  EXPECT_EQ(std::string(bytes.data(), 8), "E2DCTEST");
  const char* got = nullptr;
  size_t size = 0;
  std::string error;
  ASSERT_TRUE(decodeContainer(kKind, bytes.data(), bytes.size(), &got, &size, &error)) << error;
  EXPECT_EQ(got, bytes.data() + kContainerHeaderBytes);  // points into the data, no copy
  EXPECT_EQ(std::string(got, size), "twelve bytes");
  const std::vector<char> empty = encodeContainer(kKind, nullptr, 0);
  ASSERT_TRUE(decodeContainer(kKind, empty.data(), empty.size(), &got, &size, &error)) << error;
  EXPECT_EQ(size, 0u);
}

TEST(ContainerFile, EachDamageHasItsOwnMessage) {
  const std::vector<char> payload = payloadOf("12345");
  const std::vector<char> good = encodeContainer(kKind, payload.data(), payload.size());
  EXPECT_EQ(decodeError(std::vector<char>(good.begin(), good.begin() + 10)),
            "truncated: 10 bytes is shorter than the header");
  std::vector<char> magic = good;
  magic[0] = 'X';
  EXPECT_EQ(decodeError(magic), "not an e2dc test file (bad magic)");
  const ContainerKind newer = {"E2DCTEST", 4, "test file"};
  EXPECT_NE(decodeError(good, newer).find("format version 3, this build reads version 4"),
            std::string::npos)
      << decodeError(good, newer);
  EXPECT_EQ(decodeError(std::vector<char>(good.begin(), good.end() - 1)),
            "truncated: header promises 5 payload bytes, file has 4");
  std::vector<char> padded = good;
  padded.push_back('!');
  EXPECT_EQ(decodeError(padded), "corrupt: header promises 5 payload bytes, file has 6");
  std::vector<char> flipped = good;
  flipped.back() ^= 1;
  EXPECT_EQ(decodeError(flipped), "corrupt: checksum mismatch");
}

TEST(ContainerFile, DirectoryOfAPath) {
  EXPECT_EQ(directoryOf("name"), ".");
  EXPECT_EQ(directoryOf("/name"), "/");
  EXPECT_EQ(directoryOf("a/b/c"), "a/b");
  EXPECT_EQ(temporaryPath("a/b"), "a/b.tmp");
}

TEST_F(ContainerFileTest, AnAtomicWriteReplacesTheFileAndLeavesNoTemporary) {
  const std::string path = dir_ + "/f";
  std::string error;
  ASSERT_TRUE(writeFileAtomically(path, payloadOf("first"), &error)) << error;
  ASSERT_TRUE(writeFileAtomically(path, payloadOf("second"), &error)) << error;
  EXPECT_FALSE(exists(temporaryPath(path)));
  std::vector<char> read;
  ASSERT_TRUE(readWholeFile(path, 1 << 20, &read, &error)) << error;
  EXPECT_EQ(std::string(read.begin(), read.end()), "second");
}

TEST_F(ContainerFileTest, TheStepsOfAWriteNameWhatFailed) {
  std::string error;
  const std::string missing = dir_ + "/no/such/folder/f";
  EXPECT_FALSE(writeTemporary(missing, payloadOf("x"), &error));
  EXPECT_NE(error.find("cannot write '" + missing + ".tmp'"), std::string::npos) << error;
  const std::string path = dir_ + "/g";
  EXPECT_FALSE(commitTemporary(path, &error));  // nothing written
  EXPECT_NE(error.find("cannot rename '" + path + ".tmp' to '" + path + "'"), std::string::npos)
      << error;
  ASSERT_TRUE(writeTemporary(path, payloadOf("y"), &error)) << error;
  EXPECT_TRUE(exists(temporaryPath(path)));
  EXPECT_FALSE(exists(path)) << "nothing is renamed before commitTemporary";
  ASSERT_TRUE(commitTemporary(path, &error)) << error;
  EXPECT_TRUE(exists(path));
  EXPECT_TRUE(syncDirectoryOf(path, &error)) << error;
  EXPECT_FALSE(syncDirectoryOf(missing, &error));
  EXPECT_NE(error.find("cannot flush the directory"), std::string::npos) << error;
}

TEST_F(ContainerFileTest, AStreamedContainerIsTheEncodedOne) {
  std::string payload;
  for (int i = 0; i < 300000; ++i) payload += static_cast<char>('a' + i % 26);  // several chunks
  const std::string path = dir_ + "/s";
  std::string error;
  {
    ContainerStream stream(kKind, path);
    ASSERT_TRUE(stream.open(&error)) << error;
    stream.payload().putRaw(payload.data(), 100);
    stream.payload().putRaw(payload.data() + 100, payload.size() - 100);
    ASSERT_TRUE(stream.finish(&error)) << error;
    EXPECT_EQ(stream.payloadBytes(), payload.size());
  }
  ASSERT_TRUE(exists(temporaryPath(path))) << "finished, not yet in place";
  ASSERT_TRUE(commitTemporary(path, &error)) << error;
  std::vector<char> read;
  ASSERT_TRUE(readWholeFile(path, 1 << 20, &read, &error)) << error;
  EXPECT_EQ(read, encodeContainer(kKind, payload.data(), payload.size()));
}

TEST_F(ContainerFileTest, AStreamDestroyedUnfinishedRemovesItsTemporary) {
  const std::string path = dir_ + "/u";
  std::string error;
  {
    ContainerStream stream(kKind, path);
    ASSERT_TRUE(stream.open(&error)) << error;
    stream.payload().put<uint64_t>(7);
    EXPECT_TRUE(exists(temporaryPath(path)));
  }
  EXPECT_FALSE(exists(temporaryPath(path)));
  EXPECT_FALSE(exists(path));
}

TEST_F(ContainerFileTest, TheReaderRefusesWhatItCannotOrShouldNotRead) {
  std::vector<char> read;
  std::string error;
  EXPECT_FALSE(readWholeFile(dir_ + "/none", 100, &read, &error));
  EXPECT_NE(error.find("cannot open: "), std::string::npos) << error;
  EXPECT_FALSE(readWholeFile(dir_, 100, &read, &error));
  EXPECT_EQ(error, "not a regular file");
  const std::string path = dir_ + "/big";
  ASSERT_TRUE(writeFileAtomically(path, std::vector<char>(101, 'x'), &error)) << error;
  EXPECT_FALSE(readWholeFile(path, 100, &read, &error));
  EXPECT_NE(error.find("101 bytes is larger than the limit of 100"), std::string::npos) << error;
  ASSERT_TRUE(readWholeFile(path, 101, &read, &error)) << error;
  EXPECT_EQ(read.size(), 101u);
}

}  // namespace
}  // namespace e2dc
