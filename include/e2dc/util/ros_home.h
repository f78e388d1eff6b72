// The ROS home folder, by ROS's own rule (rospkg's get_ros_home): $ROS_HOME when it is set and not
// empty, else $HOME/.ros. What e2dc keeps there by default: the stack's key file (e2dc.key,
// util/key_file.h) and the learner's checkpoints (e2dc/checkpoints/, train/run_checkpoints.h).
// A folder that does not exist yet is created with its missing parents, each mode 0700 (the key
// and the replay buffer are the user's alone); an existing one is used as it is.
#pragma once

#include <string>

namespace e2dc {

// The ROS home of this process's environment, created when missing. False with *error naming the
// variable, the path and the reason (neither variable set, a relative path, a file in the way, no
// permission).
bool rosHome(std::string* path, std::string* error);

// The same for given values of ROS_HOME and HOME (null or empty: unset), for tests.
bool rosHomeFrom(const char* rosHomeVar, const char* homeVar, std::string* path,
                 std::string* error);

// A folder under the ROS home (`sub`, relative, e.g. "e2dc/checkpoints"), created like the home.
bool rosHomeFolder(const std::string& sub, std::string* path, std::string* error);

// Creates `dir` and its missing parents, mode 0700 each; an existing directory is fine. False
// with *error naming the path that could not be made.
bool makeFolders(const std::string& dir, std::string* error);

}  // namespace e2dc
