// Writes the fuzzers' seed corpora: valid inputs of each reader, from the fuzz learner's sizes.
//   make_seeds <fuzz/corpus>
// Run by hand after a format change, and commit the output (the other files there, inputs the
// fuzzers once failed on, are kept as they are):
//   cmake --build build/.ws/fuzz-build --target make_seeds
//   build/.ws/fuzz-build/make_seeds fuzz/corpus
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/weights_file.h"
#include "e2dc/util/rng.h"
#include "fuzz_setup.h"
#ifdef E2DC_FUZZ_MESSAGES
#include <ros/serialization.h>

#include "conversions.h"
#include "e2dc/SetWeights.h"
#include "e2dc/Transition.h"
#endif

namespace {

using namespace e2dc;

void write(const std::string& dir, const std::string& name, const std::vector<char>& bytes) {
  ::mkdir(dir.c_str(), 0755);
  std::ofstream(dir + "/" + name, std::ios::binary).write(bytes.data(), bytes.size());
  std::printf("%s/%s: %zu bytes\n", dir.c_str(), name.c_str(), bytes.size());
}

void write(const std::string& dir, const std::string& name, const std::string& text) {
  write(dir, name, std::vector<char>(text.begin(), text.end()));
}

// `count` random transitions, then `updates` learner updates on them.
void train(rl::Learner<float>* learner, rl::ReplayBuffer* replay, int count, int updates) {
  Rng rng(7);
  std::string error;
  for (int k = 0; k < count; ++k) {
    float obs[3], act[1], next[3];
    for (float& v : obs) v = static_cast<float>(rng.uniform(-1, 1));
    act[0] = static_cast<float>(rng.uniform(-1, 1));
    for (float& v : next) v = static_cast<float>(rng.uniform(-1, 1));
    if (!replay->add(obs, 3, act, 1, static_cast<float>(rng.normal()), next, 3, k % 5 == 4,
                     &error)) {
      std::fprintf(stderr, "make_seeds: %s\n", error.c_str());
      std::exit(1);
    }
  }
  const int b = learner->config().batchSize;
  replay->reserveBatch(b);
  rl::Batch<float> batch;
  for (int u = 0; u < updates; ++u) {
    replay->sample(b, rng, &batch);
    learner->update(batch);
  }
}

#ifdef E2DC_FUZZ_MESSAGES
template <class M>
std::vector<char> serialized(uint8_t selector, const M& msg) {
  const uint32_t n = ros::serialization::serializationLength(msg);
  std::vector<char> out(1 + n);
  out[0] = static_cast<char>(selector);
  ros::serialization::OStream s(reinterpret_cast<uint8_t*>(out.data()) + 1, n);
  ros::serialization::serialize(s, msg);
  return out;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds <fuzz/corpus directory>\n");
    return 2;
  }
  const std::string root = argv[1];
  ::mkdir(root.c_str(), 0755);

  // Checkpoints: a fresh learner with an empty buffer, and one after updates on a wrapped buffer.
  {
    rl::Learner<float> learner(fuzz::learnerConfig());
    rl::ReplayBuffer replay(3, 1, fuzz::kReplayCapacity);
    write(root + "/checkpoint", "fresh_empty", rl::encodeCheckpoint(learner, replay, {}));
    train(&learner, &replay, 11, 2);
    write(root + "/checkpoint", "trained_wrapped",
          rl::encodeCheckpoint(learner, replay, {'t', 'r', 'a', 'i', 'n'}));
  }

  // Weights files: the fuzz learner's (which checkSnapshot accepts), a small one, an empty one.
  rl::Learner<float> learner(fuzz::learnerConfig());
  const rl::WeightSnapshot snap = learner.snapshot();
  write(root + "/weights", "learner", rl::encodeWeights(snap));
  rl::WeightSnapshot small;
  small.version = 3;
  small.layout = {{"policy/w", 1, 2, 0}, {"z1/b", 1, 1, 2}};
  small.data = {0.5f, -1.0f, 2.0f};
  write(root + "/weights", "small", rl::encodeWeights(small));
  write(root + "/weights", "empty", rl::encodeWeights(rl::WeightSnapshot{}));

  // Flat YAML: the corners of the format (config/ is added as seeds at run time too).
  const std::string y = root + "/flat_yaml";
  write(y, "comments_quotes",
        "# a comment\n---\nvariant: e2dc  # trailing\nname: \"a # not a comment\"\n"
        "other: 'single # quoted'\nempty:\nurl: a:b\ntab:\tx\r\n");
  write(y, "numbers", "i: 1e6\nd: -2.5e-3\nb: true\nbig: 9.3e18\nnan: nan\nhex: 0x10\n");
  write(y, "nested", "outer:\n  inner: 1\n");
  write(y, "no_colon", "just text\n");
  write(y, "unterminated_quote", "k: \"open # x\nk2: 'a\n");

#ifdef E2DC_FUZZ_MESSAGES
  const std::string m = root + "/messages";
  e2dc::SetWeights::Request req;
  nodes::snapshotToRequest(snap, &req);
  write(m, "set_weights_learner", serialized(0, req));
  nodes::snapshotToRequest(small, &req);
  write(m, "set_weights_small", serialized(0, req));
  e2dc::Transition t;
  t.header.stamp.sec = 1700000000;
  t.header.stamp.nsec = 5;
  t.header.frame_id = "map";
  t.agent = "agent_0";
  t.seq = 12;
  t.episode = 2;
  t.step = 7;
  t.observation = {0.1f, 0.2f, 0.3f};
  t.action = {-0.5f};
  t.reward = 1.5f;
  t.next_observation = {0.4f, 0.5f, 0.6f};
  t.truncated = true;
  t.policy_version = 40;
  write(m, "transition", serialized(1, t));
  t.observation = {0.1f};
  t.reward = std::numeric_limits<float>::quiet_NaN();
  write(m, "transition_bad", serialized(1, t));
#endif
  return 0;
}
