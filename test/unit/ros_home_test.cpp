// Tests of the ROS home rule: $ROS_HOME, else $HOME/.ros; folders created mode 0700 with their
// parents; refusals named (the one that needs an unprivileged user as one, also under root).
#include "e2dc/util/ros_home.h"

#include <grp.h>
#include <gtest/gtest.h>
#include <pwd.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "scoped_env.h"
#include "temp_folder.h"

namespace e2dc {
namespace {

class RosHomeTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(dir_.empty()); }
  static int mode(const std::string& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0 ? static_cast<int>(st.st_mode & 07777) : -1;
  }
  testing::TempFolder folder_{"ros_home_test"};
  const std::string dir_ = folder_.path();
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

// rosHomeFrom(nullptr, home) in a child process with the user's ids: true with *error filled.
// Root may create folders anywhere, so a test run as root (as these machines run) drops to an
// unprivileged user there (nobody, 65534 in Debian's base system) instead of being skipped.
bool refusedAs(uid_t uid, gid_t gid, const std::string& home, std::string* error) {
  int out[2];
  if (::pipe(out) != 0) return false;
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(out[0]);
    if (::getuid() != uid && (::setgroups(0, nullptr) != 0 || ::setresgid(gid, gid, gid) != 0 ||
                              ::setresuid(uid, uid, uid) != 0 || ::geteuid() != uid))
      ::_exit(2);
    std::string found, why;
    const bool made = rosHomeFrom(nullptr, home.c_str(), &found, &why);
    const ssize_t written = ::write(out[1], why.data(), why.size());
    ::_exit(made || written != static_cast<ssize_t>(why.size()) ? 1 : 0);
  }
  ::close(out[1]);
  char buf[4096];
  ssize_t n;
  error->clear();
  while ((n = ::read(out[0], buf, sizeof buf)) > 0) error->append(buf, static_cast<size_t>(n));
  ::close(out[0]);
  int status = -1;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 2) << "could not drop to uid " << uid;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

TEST_F(RosHomeTest, AFolderThatCannotBeMadeIsNamed) {
  uid_t uid = ::getuid();
  gid_t gid = ::getgid();
  if (::geteuid() == 0) {
    const struct passwd* nobody = ::getpwnam("nobody");
    ASSERT_NE(nobody, nullptr) << "no user 'nobody' to run the case as";
    uid = nobody->pw_uid;
    gid = nobody->pw_gid;
    ASSERT_NE(uid, 0u);
    ASSERT_EQ(::chown(dir_.c_str(), uid, gid), 0);
  }
  ASSERT_EQ(::chmod(dir_.c_str(), 0500), 0);  // the user's own folder, not writable
  std::string error;
  EXPECT_TRUE(refusedAs(uid, gid, dir_, &error));
  ASSERT_EQ(::chmod(dir_.c_str(), 0700), 0);
  EXPECT_NE(error.find("cannot create '" + dir_ + "/.ros'"), std::string::npos) << error;
  EXPECT_NE(error.find("HOME"), std::string::npos) << error;
  EXPECT_EQ(mode(dir_ + "/.ros"), -1);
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
