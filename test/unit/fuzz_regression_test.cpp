// Inputs from the fuzzers (fuzz/), kept as tests of the plain build: a checkpoint whose header
// promises a 4 GB weights section in an 80-byte file is refused by loadCheckpointWeights before it
// allocates anything (checkpoint_fuzzer's out-of-memory input).
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <new>
#include <string>
#include <vector>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/util/container_file.h"

namespace e2dc {
namespace rl {
namespace {

// The process's virtual size now, from /proc/self/statm (pages).
uint64_t virtualBytes() {
  std::ifstream in("/proc/self/statm");
  uint64_t pages = 0;
  in >> pages;
  return pages * static_cast<uint64_t>(sysconf(_SC_PAGESIZE));
}

TEST(FuzzRegression, CheckpointWeightsSizeBeyondTheFileIsRefusedWithoutAllocatingIt) {
  char tmpl[] = "/tmp/e2dc_fuzz_regression_XXXXXX";
  const int fd = mkstemp(tmpl);
  ASSERT_GE(fd, 0);
  close(fd);
  const std::string path = tmpl;
  {
    // A checkpoint container header, then a weights section size of 4 GB - 1 and a few bytes.
    std::vector<char> bytes(kContainerHeaderBytes + 8 + 40, 0);
    std::memcpy(bytes.data(), "E2DCCKPT", 8);
    const uint32_t version = kCheckpointFormatVersion;
    std::memcpy(bytes.data() + 8, &version, 4);
    const uint64_t n = (uint64_t(1) << 32) - 1;
    std::memcpy(bytes.data() + kContainerHeaderBytes, &n, 8);
    std::ofstream(path, std::ios::binary).write(bytes.data(), bytes.size());
  }
  // In a child with 1 GB of address space to spare: allocating the section would fail there.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const rlim_t limit = virtualBytes() + (rlim_t(1) << 30);
    const struct rlimit lim = {limit, limit};
    if (setrlimit(RLIMIT_AS, &lim) != 0) _exit(4);
    WeightSnapshot snap;
    std::string error;
    try {
      if (loadCheckpointWeights(path, &snap, &error)) _exit(1);
    } catch (const std::bad_alloc&) {
      _exit(2);
    }
    _exit(error.find("truncated in the weights section") != std::string::npos ? 0 : 3);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  std::remove(path.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "the child died of signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "1: accepted, 2: tried to allocate the promised 4 GB, 3: another message, 4: setrlimit";
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
