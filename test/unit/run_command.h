// Runs a shell command for a test and returns its exit status and its output (stdout and stderr);
// where the built programs are.
#pragma once

#include <limits.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>

namespace e2dc {
namespace testing {

struct CommandResult {
  int status = -1;  // the exit status, -1 if it did not exit normally
  std::string output;
};

inline CommandResult runCommand(const std::string& cmd) {
  CommandResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int s = pclose(p);
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return r;
}

// The folder of the running test program, where the built tools are too (devel/lib/e2dc).
inline std::string binDir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  const std::string self(buf);
  return self.substr(0, self.rfind('/'));
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace testing
}  // namespace e2dc
