// The shape of the code, checked: every C and C++ file is clang-formatted with the repository's
// .clang-format, and no core file (include/e2dc, src outside src/nodes) includes a ROS header.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> sources(const std::vector<std::string>& dirs) {
  std::vector<fs::path> out;
  for (const auto& d : dirs) {
    const fs::path root = fs::path(E2DC_SOURCE_DIR) / d;
    if (!fs::exists(root)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".cpp" || ext == ".h" || ext == ".c"))
        out.push_back(e.path());
    }
  }
  return out;
}

TEST(Style, CoreIncludesNoRosHeader) {
  const std::regex ros("#include\\s*[<\"](ros/|tf2_ros/|tf2/|std_msgs/|geometry_msgs/|e2dc/[A-Z])");
  int checked = 0;
  for (const auto& p : sources({"include/e2dc", "src/nn", "src/rl", "src/sim", "src/util",
                                "src/train", "src/tools", "src/render"})) {
    std::ifstream in(p);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      EXPECT_FALSE(std::regex_search(line, ros)) << p << ":" << n << ": " << line;
    }
    ++checked;
  }
  EXPECT_GT(checked, 40);
}

TEST(Style, EveryFileIsClangFormatted) {
  if (std::system("clang-format --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "clang-format is not installed";
  int checked = 0;
  for (const auto& p : sources({"include", "src", "test", "bench"})) {
    const std::string cmd =
        "clang-format --style=file --dry-run --Werror '" + p.string() + "' > /dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << p << " is not clang-formatted (make format)";
    ++checked;
  }
  EXPECT_GT(checked, 60);
}

}  // namespace
