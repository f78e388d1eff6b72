// Tests of the shared-secret key file: creation (mode 0600, one line of hex, never clobbering a
// concurrent creator's file) and every refusal on reading.
#include "e2dc/util/key_file.h"

#include <dirent.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scoped_env.h"
#include "temp_folder.h"

namespace e2dc {
namespace {

class KeyFileTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(dir_.empty()); }
  testing::TempFolder folder_{"key_test"};
  const std::string dir_ = folder_.path();
  std::string path_ = dir_ + "/key";

  // Writes text to path_ with the given mode.
  void write(const std::string& text, mode_t mode = 0600) {
    std::ofstream(path_) << text;
    ASSERT_EQ(chmod(path_.c_str(), mode), 0);
  }

  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    DIR* d = opendir(dir_.c_str());
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") out.push_back(n);
    }
    closedir(d);
    return out;
  }

  // Expects loading to fail with an error containing `word`, leaving *key as it was.
  void expectRefused(const std::string& word, bool create = false) {
    Key key{{1, 2, 3}};
    std::string error;
    EXPECT_FALSE(loadOrCreateKey(path_, create, &key, &error));
    EXPECT_NE(error.find(word), std::string::npos) << "error '" << error << "' lacks '" << word;
    EXPECT_NE(error.find(path_), std::string::npos) << "error '" << error << "' lacks the path";
    EXPECT_EQ(key.bytes, (std::vector<uint8_t>{1, 2, 3}));
  }
};

TEST_F(KeyFileTest, CreatesA32ByteKeyWithMode0600AndReadsItBack) {
  Key key;
  std::string error;
  ASSERT_TRUE(loadOrCreateKey(path_, true, &key, &error)) << error;
  EXPECT_EQ(key.bytes.size(), kNewKeyBytes);
  struct stat st;
  ASSERT_EQ(stat(path_.c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  const std::string text = testing::fileText(path_);
  ASSERT_EQ(text.size(), 2 * kNewKeyBytes + 1);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.find_first_not_of("0123456789abcdef"), 2 * kNewKeyBytes);
  // The temporary file is gone.
  EXPECT_EQ(entries(), std::vector<std::string>{"key"});

  Key again;
  ASSERT_TRUE(loadOrCreateKey(path_, false, &again, &error)) << error;
  EXPECT_EQ(again.bytes, key.bytes);
  ASSERT_TRUE(loadOrCreateKey(path_, true, &again, &error)) << error;  // no new key
  EXPECT_EQ(again.bytes, key.bytes);
}

TEST_F(KeyFileTest, ModeIs0600EvenUnderAPermissiveUmask) {
  const mode_t old = umask(0);
  Key key;
  std::string error;
  const bool ok = loadOrCreateKey(path_, true, &key, &error);
  umask(old);
  ASSERT_TRUE(ok) << error;
  struct stat st;
  ASSERT_EQ(stat(path_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
}

TEST_F(KeyFileTest, TwoKeysAreDifferent) {
  Key a, b;
  std::string error;
  ASSERT_TRUE(loadOrCreateKey(path_, true, &a, &error)) << error;
  ASSERT_TRUE(loadOrCreateKey(dir_ + "/other", true, &b, &error)) << error;
  EXPECT_NE(a.bytes, b.bytes);
}

TEST_F(KeyFileTest, ReadsAKeyWrittenByHand) {
  write("00112233445566778899AABBCCDDEEFF\r\n");  // 16 bytes, upper case, CRLF
  Key key;
  std::string error;
  ASSERT_TRUE(loadOrCreateKey(path_, false, &key, &error)) << error;
  ASSERT_EQ(key.bytes.size(), 16u);
  EXPECT_EQ(key.bytes[0], 0x00);
  EXPECT_EQ(key.bytes[1], 0x11);
  EXPECT_EQ(key.bytes[15], 0xff);
  write(std::string(128, 'a'));  // 64 bytes, no newline: the longest
  ASSERT_TRUE(loadOrCreateKey(path_, false, &key, &error)) << error;
  EXPECT_EQ(key.bytes.size(), 64u);
}

TEST_F(KeyFileTest, RefusesAMissingFileWithoutCreate) {
  expectRefused("does not exist");
  EXPECT_TRUE(entries().empty());
}

TEST_F(KeyFileTest, RefusesAFileOthersMayReadOrWrite) {
  for (mode_t mode : {0640, 0604, 0602, 0620, 0660, 0644, 0601}) {
    write(std::string(64, 'a'), mode);
    SCOPED_TRACE(mode);
    expectRefused("chmod 600 " + path_);
    expectRefused("chmod 600 " + path_, true);  // create does not replace it either
  }
  write(std::string(64, 'a'), 0644);
  expectRefused("mode 0644");
}

TEST_F(KeyFileTest, RefusesWhatIsNotARegularFile) {
  ASSERT_EQ(mkdir(path_.c_str(), 0700), 0);
  expectRefused("not a regular file");
  expectRefused("not a regular file", true);
  ASSERT_EQ(rmdir(path_.c_str()), 0);
  // A FIFO: refused at once, not waited on for a writer.
  ASSERT_EQ(mkfifo(path_.c_str(), 0600), 0);
  expectRefused("not a regular file");
}

TEST_F(KeyFileTest, FollowsALinkToAGoodFileButChecksTheTarget) {
  const std::string target = dir_ + "/target";
  std::ofstream(target) << std::string(64, 'b') << "\n";
  ASSERT_EQ(chmod(target.c_str(), 0600), 0);
  ASSERT_EQ(symlink(target.c_str(), path_.c_str()), 0);
  Key key;
  std::string error;
  ASSERT_TRUE(loadOrCreateKey(path_, false, &key, &error)) << error;
  EXPECT_EQ(key.bytes, std::vector<uint8_t>(32, 0xbb));
  ASSERT_EQ(chmod(target.c_str(), 0644), 0);
  expectRefused("chmod 600");
}

TEST_F(KeyFileTest, RefusesADanglingLinkInsteadOfLooping) {
  ASSERT_EQ(symlink((dir_ + "/nowhere").c_str(), path_.c_str()), 0);
  expectRefused("does not exist");
  expectRefused("dangling", true);
}

TEST_F(KeyFileTest, RefusesAFileOfAnotherUser) {
  if (geteuid() == 0) {
    write(std::string(64, 'a'));
    ASSERT_EQ(chown(path_.c_str(), 65534, 65534), 0);
  } else {
    // Tests run as a user: a root-owned, world-readable file shows the owner check comes first.
    path_ = "/etc/passwd";
  }
  expectRefused("is owned by uid");
}

TEST_F(KeyFileTest, RefusesTextThatIsNotOneLineOfHex) {
  write("");
  expectRefused("is empty");
  write("\n");
  expectRefused("is empty");
  write(std::string(63, 'a') + "g\n");
  expectRefused("other than a hex digit at byte 63");
  write(std::string(32, 'a') + "\n" + std::string(32, 'a') + "\n");  // two lines
  expectRefused("other than a hex digit at byte 32");
  write(" " + std::string(64, 'a'));
  expectRefused("other than a hex digit at byte 0");
  write(std::string(63, 'a') + "\n");
  expectRefused("63 hex digits, an odd number");
}

TEST_F(KeyFileTest, RefusesKeysTooShortOrTooLong) {
  write(std::string(30, 'a') + "\n");  // 15 bytes
  expectRefused("holds a 15-byte key");
  write(std::string(130, 'a') + "\n");  // 65 bytes
  expectRefused("holds a 65-byte key");
  write(std::string(1000, 'a'));
  expectRefused("512 bytes or longer");
}

// Several processes creating the same key at once: one key wins, every process reads that one,
// and no temporary file is left behind.
TEST_F(KeyFileTest, ConcurrentCreatorsAgreeOnOneKey) {
  constexpr int kProcs = 8;
  for (int trial = 0; trial < 5; ++trial) {
    unlink(path_.c_str());
    int start[2];
    ASSERT_EQ(pipe(start), 0);
    std::vector<pid_t> pids;
    std::vector<int> outs;
    for (int i = 0; i < kProcs; ++i) {
      int out[2];
      ASSERT_EQ(pipe(out), 0);
      const pid_t pid = fork();
      ASSERT_GE(pid, 0);
      if (pid == 0) {
        close(start[1]);
        close(out[0]);
        char c;
        (void)!read(start[0], &c, 1);  // all children start when the parent closes the pipe
        Key key;
        std::string error;
        std::string reply = loadOrCreateKey(path_, true, &key, &error) ? "ok " : "error " + error;
        for (uint8_t b : key.bytes) reply += std::to_string(b) + ",";
        (void)!::write(out[1], reply.data(), reply.size());
        _exit(0);
      }
      close(out[1]);
      pids.push_back(pid);
      outs.push_back(out[0]);
    }
    close(start[0]);
    close(start[1]);
    std::vector<std::string> replies;
    for (int i = 0; i < kProcs; ++i) {
      std::string r;
      char buf[512];
      ssize_t n;
      while ((n = read(outs[i], buf, sizeof buf)) > 0) r.append(buf, static_cast<size_t>(n));
      close(outs[i]);
      int status = 0;
      waitpid(pids[i], &status, 0);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
      replies.push_back(r);
    }
    Key onDisk;
    std::string error;
    ASSERT_TRUE(loadOrCreateKey(path_, false, &onDisk, &error)) << error;
    std::string expected = "ok ";
    for (uint8_t b : onDisk.bytes) expected += std::to_string(b) + ",";
    for (int i = 0; i < kProcs; ++i)
      EXPECT_EQ(replies[i], expected) << "process " << i << " of trial " << trial;
    EXPECT_EQ(entries(), std::vector<std::string>{"key"}) << "trial " << trial;
  }
}

// key_file: auto is e2dc.key in the ROS home, whose folder a missing ~/.ros or $ROS_HOME does not
// stop: it is made (the launch files' default failed on a HOME without .ros).
TEST_F(KeyFileTest, AutoIsTheRosHomesKeyAndItsFolderIsMade) {
  const std::string home = dir_ + "/not/yet/ros";
  const ScopedEnv rosHomeVar("ROS_HOME", home);
  std::string path, error;
  EXPECT_TRUE(resolveKeyFile(kAutoKeyFile, &path, &error)) << error;
  EXPECT_EQ(path, home + "/e2dc.key");
  Key key;
  EXPECT_TRUE(loadOrCreateKey(path, /*create=*/true, &key, &error)) << error;
  EXPECT_EQ(key.bytes.size(), kNewKeyBytes);
  struct stat st;
  ASSERT_EQ(::stat(home.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  // Any other value is the path itself.
  EXPECT_TRUE(resolveKeyFile(path_, &path, &error));
  EXPECT_EQ(path, path_);
}

}  // namespace
}  // namespace e2dc
