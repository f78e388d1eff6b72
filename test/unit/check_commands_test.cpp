// scripts/check_commands.py: every command the repository calls comes from a package that
// scripts/install_deps.sh installs. Checked on the repository itself, with packages dropped from
// the list (the check must then fail naming the command and the package), and on a small
// constructed repository whose commands are known.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "run_command.h"

namespace {

namespace fs = std::filesystem;

using e2dc::testing::CommandResult;
using Result = CommandResult;

Result check(const std::string& args) {
  return e2dc::testing::runCommand(std::string("/usr/bin/python3 ") + E2DC_SOURCE_DIR +
                                   "/scripts/check_commands.py " + args);
}

bool has(const std::string& text, const std::string& part) {
  return e2dc::testing::contains(text, part);
}

TEST(CheckCommands, RepositoryCommandsAllComeFromInstalledDeps) {
  const Result r = check("");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r.output, "commands the repository calls come from packages")) << r.output;
}

TEST(CheckCommands, FailsNamingCommandAndPackageWhenAPackageIsDropped) {
  // rosrun (the test that starts the learner by hand, the README) comes from rosbash.
  Result r = check("--without rosbash");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(has(r.output, "`rosrun` (test/ros/resume_test.py")) << r.output;
  EXPECT_TRUE(has(r.output, "Debian package rosbash")) << r.output;
  // clang-format is run by the Makefile and the style test.
  r = check("--without clang-format");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(has(r.output, "`clang-format` (Makefile:")) << r.output;
  EXPECT_TRUE(has(r.output, "`clang-format` (test/unit/style_test.cpp:")) << r.output;
}

class ConstructedRepo : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("e2dc_check_commands_" + std::to_string(getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "scripts");
    write("package.xml", "<package><name>demo</name></package>\n");
    // Only make (and what every Debian system has) is installed by this repository's list.
    write("scripts/install_deps.sh", "#!/bin/bash\npkgs=(\n  make\n)\n");
  }
  void TearDown() override { fs::remove_all(root_); }
  void write(const std::string& rel, const std::string& text) {
    fs::create_directories((root_ / rel).parent_path());
    std::ofstream(root_ / rel) << text;
  }
  fs::path root_;
};

TEST_F(ConstructedRepo, FindsCommandsBehindWrappersPipesAndSubstitutions) {
  write("Makefile",
        "all:\n\t@cd $(WS) && timeout -s INT 5 nohup rostopic list | grep -q x\n"
        "\techo $$(git rev-parse HEAD)\n");
  write("README.md",
        "Inline `rosservice list` counts, `threads: 1` does not.\n\n"
        "```bash\nrosrun demo tool.py\n```\n\n```text\nmerge GEMM 1 thread\n```\n\n"
        "```console\n$ rosbag info x.bag\noutput line\n```\n");
  // The documentation's pages are read like the README: CHANGELOG.md and docs/, nested ones too.
  write("CHANGELOG.md", "Renamed: `rosparam get /x` works.\n");
  write("docs/guide/page.md", "Text.\n\n```bash\nroswtf\n```\n");
  write("scripts/run.sh",
        "#!/bin/bash\nfor a in \"$@\"; do echo \"$a\"; done\n$SUDO catkin_make\n"
        "x=(\n  notacommand\n)\n");
  const Result r = check("--root " + root_.string());
  EXPECT_EQ(r.status, 1) << r.output;
  for (const char* expected :
       {"`rostopic` (Makefile:2)", "`git` (Makefile:3)", "`rosservice` (README.md:1)",
        "`rosrun` (README.md:4)", "`rosbag` (README.md:12)", "`catkin_make` (scripts/run.sh:3)",
        "`rosparam` (CHANGELOG.md:1)", "`roswtf` (docs/guide/page.md:4)"})
    EXPECT_TRUE(has(r.output, expected)) << expected << " missing from\n" << r.output;
  // grep, timeout, nohup, echo and the shebang's bash come with every Debian system; prose,
  // output lines, loop variables and array elements are not commands.
  for (const char* absent : {"`grep`", "`timeout`", "`nohup`", "`bash`", "`threads:`", "`merge`",
                             "`output`", "`a`", "`notacommand`", "`make`"})
    EXPECT_FALSE(has(r.output, absent)) << absent << " reported in\n" << r.output;
}

TEST_F(ConstructedRepo, PassesWhenEveryCommandIsCovered) {
  write("Makefile", "all:\n\tmake -C sub\n\tgrep -q x y || true\n");
  const Result r = check("--root " + root_.string());
  EXPECT_EQ(r.status, 0) << r.output;
}

}  // namespace
