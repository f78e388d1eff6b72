// libFuzzer target: rl::decodeCheckpoint on arbitrary bytes, once as given (the container checks)
// and once with a consistent header (the learner, replay and trainer sections); what it accepts
// must save and load again. The bytes are also read as a file by rl::loadCheckpointWeights, the
// agent's reader of a checkpoint's front, which works on a path (an in-memory file here).
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/rl/checkpoint.h"
#include "fuzz_setup.h"

namespace {

struct State {
  e2dc::rl::Learner<float> learner{e2dc::fuzz::learnerConfig()};
  e2dc::rl::ReplayBuffer replay{3, 1, e2dc::fuzz::kReplayCapacity};
  std::vector<char> extra, fixed;
  std::string error;
  int fd = memfd_create("checkpoint_fuzzer", MFD_CLOEXEC);
  std::string path = "/proc/self/fd/" + std::to_string(fd);
};

State& state() {
  static State* s = new State;  // never destroyed: no teardown order to worry about
  return *s;
}

void decode(const char* data, size_t size) {
  State& s = state();
  if (!e2dc::rl::decodeCheckpoint(data, size, &s.learner, &s.replay, &s.extra, &s.error)) {
    if (s.error.empty()) {
      std::fprintf(stderr, "decodeCheckpoint refused without a message\n");
      std::abort();
    }
    return;
  }
  const std::vector<char> again = e2dc::rl::encodeCheckpoint(s.learner, s.replay, s.extra);
  if (!e2dc::rl::decodeCheckpoint(again.data(), again.size(), &s.learner, &s.replay, &s.extra,
                                  &s.error)) {
    std::fprintf(stderr, "an accepted checkpoint, saved again, is refused: %s\n", s.error.c_str());
    std::abort();
  }
}

void loadWeights(const uint8_t* data, size_t size) {
  State& s = state();
  if (s.fd < 0 || ftruncate(s.fd, 0) != 0 ||
      pwrite(s.fd, data, size, 0) != static_cast<ssize_t>(size)) {
    std::perror("checkpoint_fuzzer: writing the in-memory file");
    std::abort();
  }
  e2dc::rl::WeightSnapshot snap;
  std::string error;
  if (!e2dc::rl::loadCheckpointWeights(s.path, &snap, &error) && error.empty()) {
    std::fprintf(stderr, "loadCheckpointWeights refused without a message\n");
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  State& s = state();
  s.error.clear();
  decode(reinterpret_cast<const char*>(data), size);
  if (e2dc::fuzz::withConsistentHeader(data, size, &s.fixed)) {
    s.error.clear();
    decode(s.fixed.data(), s.fixed.size());
  }
  loadWeights(data, size);
  return 0;
}
