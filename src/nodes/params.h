// Parameter loading shared by the nodes: ROS parameters of any scalar type read as the strings the
// core's option table parses, so a key means the same in config/*.yaml, the trainer and here.
// Every function fills *error naming the bad key and value; the node refuses to start with it.
#pragma once

#include <ros/ros.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "e2dc/rl/config.h"

namespace e2dc {
namespace nodes {

// Start-up checks: a node refuses to start (its main catches this and logs it) with the message.
inline void require(bool ok, const std::string& error) {
  if (!ok) throw std::runtime_error(error);
}

// The value of a private parameter as text (ints, doubles, bools and strings). False if absent.
bool paramText(const ros::NodeHandle& pnh, const std::string& key, std::string* out);

// Fills the learner and actor configuration from private parameters: "variant" first (it sets the
// variant's defaults), then every other key of rl::listOptions that is set; then validates.
// obsDim/actDim come from dims(). The actor keys are checked too.
bool loadRlConfig(const ros::NodeHandle& pnh, int obsDim, int actDim, rl::LearnerConfig* learner,
                  rl::ActorConfig* actor, std::string* error);

// The core task: the `task` parameter, or when only `model` (an MJCF path) is set, the model
// file's name without .xml (models/hopper.xml -> hopper); cartpole when neither is set.
std::string taskName(const ros::NodeHandle& pnh);

// Observation and action sizes: the `obs_dim` / `act_dim` parameters when set (> 0), else those of
// the core task named by `task` (default cartpole) with the optional MJCF `model`.
bool loadDims(const ros::NodeHandle& pnh, int* obsDim, int* actDim, std::string* error);

// Typed parameters with a default and a range; false with *error for a wrong type or range.
bool getInt(const ros::NodeHandle& pnh, const std::string& key, int64_t def, int64_t lo, int64_t hi,
            int64_t* out, std::string* error);
bool getDouble(const ros::NodeHandle& pnh, const std::string& key, double def, double lo, double hi,
               double* out, std::string* error);
bool getBool(const ros::NodeHandle& pnh, const std::string& key, bool def, bool* out,
             std::string* error);
std::string getString(const ros::NodeHandle& pnh, const std::string& key, const std::string& def);
// A list of strings (a YAML list, or one string of space/comma separated names).
std::vector<std::string> getStringList(const ros::NodeHandle& pnh, const std::string& key);

// Rate limit for refusal warnings: the first `full` are logged, then one in every `every`.
class RefusalLog {
 public:
  explicit RefusalLog(int64_t full = 20, int64_t every = 1000) : full_(full), every_(every) {}
  // Counts one refusal; true when this one should be logged.
  bool count() {
    ++count_;
    return count_ <= full_ || count_ % every_ == 0;
  }
  int64_t total() const { return count_; }

 private:
  int64_t full_, every_, count_ = 0;
};

}  // namespace nodes
}  // namespace e2dc
