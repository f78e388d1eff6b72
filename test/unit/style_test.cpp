// The shape of the code, checked: every C and C++ file is clang-formatted with the repository's
// .clang-format, no core file (include/e2dc, src outside src/nodes) includes a ROS header, and
// every core source has a test file or a row of docs/testing.md naming the tests that cover it.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "temp_folder.h"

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

std::string fileText(const fs::path& p) {
  return e2dc::testing::fileText(p.string());
}

// Each core source has test/unit/<name>_test.cpp or a row of docs/testing.md's table naming the
// tests that exercise it and the header they include to reach it; never both, never a stale row.
TEST(Style, EveryCoreSourceHasATestOrARowHere) {
  const fs::path root = E2DC_SOURCE_DIR;
  struct Row {
    std::vector<std::string> tests;
    std::string header;
  };
  std::map<std::string, Row> rows;  // by source path
  const std::regex row("^\\| `(src/[^`]+\\.cpp)` \\| (.+) \\| `(e2dc/[^`]+\\.h)` \\|$");
  const std::regex test("`([a-z0-9_]+_test)`");
  std::istringstream doc(fileText(root / "docs/testing.md"));
  std::string line;
  while (std::getline(doc, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    Row r;
    r.header = m[3];
    const std::string tests = m[2];
    for (std::sregex_iterator t(tests.begin(), tests.end(), test), end; t != end; ++t)
      r.tests.push_back((*t)[1]);
    EXPECT_FALSE(r.tests.empty()) << line;
    EXPECT_TRUE(rows.emplace(m[1], r).second) << "two rows for " << m[1];
  }
  EXPECT_FALSE(rows.empty()) << "docs/testing.md has no table of covering tests";
  int checked = 0;
  for (const char* dir : {"src/nn", "src/rl", "src/sim", "src/train", "src/util"}) {
    for (const auto& e : fs::recursive_directory_iterator(root / dir)) {
      if (!e.is_regular_file() || e.path().extension() != ".cpp") continue;
      const std::string source = fs::relative(e.path(), root).string();
      const bool own = fs::exists(root / "test/unit" / (e.path().stem().string() + "_test.cpp"));
      const bool listed = rows.count(source) > 0;
      EXPECT_TRUE(own || listed) << source << " has neither test/unit/" << e.path().stem().string()
                                 << "_test.cpp nor a row in docs/testing.md";
      EXPECT_FALSE(own && listed) << source << " has a test file of its own: drop its row";
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
  for (const auto& r : rows) {
    EXPECT_TRUE(fs::exists(root / r.first)) << r.first << " (a row of docs/testing.md) is gone";
    for (const std::string& t : r.second.tests) {
      const fs::path file = root / "test/unit" / (t + ".cpp");
      ASSERT_TRUE(fs::exists(file)) << t << " (named for " << r.first << ") does not exist";
      EXPECT_NE(fileText(file).find("#include \"" + r.second.header + "\""), std::string::npos)
          << t << " does not include " << r.second.header << " (named for " << r.first << ")";
    }
  }
}

}  // namespace
