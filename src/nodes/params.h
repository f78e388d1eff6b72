// The nodes' private ROS parameters, read through the core's settings table (train/settings.h):
// each parameter's XmlRpc value goes to the table typed (no round trip through text), so a key
// means the same in config/*.yaml, e2dc_train's flags and here. Every message names the
// parameter; a node refuses to start with it.
#pragma once

#include <ros/ros.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "e2dc/train/settings.h"
#include "e2dc/util/hmac.h"

namespace e2dc {
namespace nodes {

// Start-up checks: a node refuses to start (its main catches this and logs it) with the message.
inline void require(bool ok, const std::string& error) {
  if (!ok) throw std::runtime_error(error);
}

// Reads every private parameter of the node: a key of the table is applied (the variant's defaults
// first), another program's key is ignored, a key of no program is logged as unknown. Then the
// observation and action sizes (the task registry's; the MJCF's when `model` is set) and one
// validate() for `program`.
bool loadSettings(const ros::NodeHandle& pnh, unsigned program, train::Settings* out,
                  std::string* error);

// The stack's shared secret from settings.keyFile (created, mode 0600, when absent): true with
// *have set when there is one; *have false (and a warning logged once) when key_file is empty.
bool loadKey(const train::Settings& settings, const std::string& node, Key* key, bool* have,
             std::string* error);

// A list of names given as one string of space or comma separated names.
std::vector<std::string> splitNames(const std::string& s);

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
