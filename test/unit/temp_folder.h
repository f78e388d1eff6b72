// A test's own folder: made under /tmp when constructed, removed with everything in it when
// destroyed; and a whole file as text.
#pragma once

#include <stdlib.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace e2dc {
namespace testing {

class TempFolder {
 public:
  // /tmp/e2dc_<name>_XXXXXX; path() is empty when it could not be made.
  explicit TempFolder(const std::string& name) {
    std::string tmpl = "/tmp/e2dc_" + name + "_XXXXXX";
    if (::mkdtemp(&tmpl[0])) path_ = tmpl;
  }
  ~TempFolder() {
    if (!path_.empty()) std::system(("rm -rf '" + path_ + "'").c_str());
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline std::string fileText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace testing
}  // namespace e2dc
