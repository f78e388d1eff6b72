// Tests of the ROS home rule: $ROS_HOME, else $HOME/.ros; folders created mode 0700 with their
// parents; refusals named.
#include "e2dc/util/ros_home.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "scoped_env.h"

namespace e2dc {
namespace {

class RosHomeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/e2dc_ros_home_test_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }
  static int mode(const std::string& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0 ? static_cast<int>(st.st_mode & 07777) : -1;
  }
  std::string dir_;
};

TEST_F(RosHomeTest, RosHomeWinsAndIsCreatedWithItsParents0700) {
  const std::string want = dir_ + "/elsewhere/ros";
  std::string home, error;
  ASSERT_TRUE(rosHomeFrom(want.c_str(), (dir_ + "/user").c_str(), &home, &error)) << error;
  EXPECT_EQ(home, want);
  EXPECT_EQ(mode(dir_ + "/elsewhere"), 0700);
  EXPECT_EQ(mode(want), 0700);
  EXPECT_EQ(mode(dir_ + "/user"), -1) << "HOME is not touched when ROS_HOME is set";
}

TEST_F(RosHomeTest, ElseHomeDotRosIsCreated) {
  ASSERT_EQ(::mkdir((dir_ + "/user").c_str(), 0755), 0);
  std::string home, error;
  ASSERT_TRUE(rosHomeFrom("", (dir_ + "/user/").c_str(), &home, &error)) << error;
  EXPECT_EQ(home, dir_ + "/user/.ros");
  EXPECT_EQ(mode(home), 0700);
  EXPECT_EQ(mode(dir_ + "/user"), 0755) << "an existing folder keeps its mode";
  ASSERT_TRUE(rosHomeFrom(nullptr, (dir_ + "/user").c_str(), &home, &error)) << error;
  EXPECT_EQ(home, dir_ + "/user/.ros");
}

TEST_F(RosHomeTest, AnExistingFolderIsUsedAsItIs) {
  const std::string want = dir_ + "/ros";
  ASSERT_EQ(::mkdir(want.c_str(), 0755), 0);
  std::string home, error;
  ASSERT_TRUE(rosHomeFrom((want + "/").c_str(), nullptr, &home, &error)) << error;
  EXPECT_EQ(home, want);
  EXPECT_EQ(mode(want), 0755);
}

TEST_F(RosHomeTest, RefusalsNameTheVariableAndThePath) {
  std::string home = "unchanged", error;
  EXPECT_FALSE(rosHomeFrom(nullptr, nullptr, &home, &error));
  EXPECT_NE(error.find("neither ROS_HOME nor HOME"), std::string::npos) << error;
  EXPECT_FALSE(rosHomeFrom("relative/ros", nullptr, &home, &error));
  EXPECT_NE(error.find("ROS_HOME"), std::string::npos) << error;
  EXPECT_NE(error.find("not an absolute path"), std::string::npos) << error;
  std::ofstream(dir_ + "/file") << "x";
  EXPECT_FALSE(rosHomeFrom((dir_ + "/file/ros").c_str(), nullptr, &home, &error));
  EXPECT_NE(error.find("'" + dir_ + "/file' is not a folder"), std::string::npos) << error;
  EXPECT_EQ(home, "unchanged");
}

TEST_F(RosHomeTest, AFolderThatCannotBeMadeIsNamed) {
  if (::geteuid() == 0) GTEST_SKIP() << "root may create folders anywhere";
  ASSERT_EQ(::chmod(dir_.c_str(), 0500), 0);
  std::string home, error;
  EXPECT_FALSE(rosHomeFrom(nullptr, dir_.c_str(), &home, &error));
  ASSERT_EQ(::chmod(dir_.c_str(), 0700), 0);
  EXPECT_NE(error.find("cannot create '" + dir_ + "/.ros'"), std::string::npos) << error;
  EXPECT_NE(error.find("HOME"), std::string::npos) << error;
}

TEST_F(RosHomeTest, FoldersUnderTheHomeOfThisProcess) {
  const ScopedEnv rosHomeVar("ROS_HOME", dir_ + "/rh");
  std::string path, error;
  EXPECT_TRUE(rosHomeFolder("e2dc/checkpoints", &path, &error)) << error;
  EXPECT_EQ(path, dir_ + "/rh/e2dc/checkpoints");
  EXPECT_EQ(mode(dir_ + "/rh/e2dc"), 0700);
  EXPECT_EQ(mode(path), 0700);
}

}  // namespace
}  // namespace e2dc
