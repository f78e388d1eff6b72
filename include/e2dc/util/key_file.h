// The shared-secret key file the learner and agents sign with: one line of hex (a new file holds
// 32 random bytes, 64 hex digits), readable by its owner only.
//
// Reading refuses, each with a message naming the path and what to do: a missing file (unless
// `create`), anything but a regular file (after following links), a file owned by another user, a
// file that group or others may read, write or execute ("chmod 600 <path>"), text that is not an
// even number of hex digits on one line, and a key shorter than kMinKeyBytes or longer than
// kMaxKeyBytes.
//
// Creating writes a temporary file in the same directory (O_CREAT | O_EXCL, mode 0600 from the
// start), fsyncs it and hard-links it to `path`, which never replaces an existing file: of two
// processes creating at once, one wins and the other reads the winner's key.
//
// The default path (key_file: auto, as the launch files pass it) is e2dc.key in the ROS home,
// $ROS_HOME else ~/.ros (util/ros_home.h), the folder created mode 0700 when missing.
#pragma once

#include <cstddef>
#include <string>

#include "e2dc/util/hmac.h"

namespace e2dc {

constexpr size_t kMinKeyBytes = 16;  // 128 bits, the least HMAC-SHA256 keys should have
constexpr size_t kMaxKeyBytes = 64;  // SHA-256's block: HMAC hashes longer keys down anyway
constexpr size_t kNewKeyBytes = 32;

// Reads the key at `path` into *key; if there is no file there and `create` is true, makes one
// with a new random key first. False with *error (naming the path and the problem) otherwise;
// *key is then unchanged.
bool loadOrCreateKey(const std::string& path, bool create, Key* key, std::string* error);

// The word for the default path in the key_file setting.
constexpr const char* kAutoKeyFile = "auto";
// The path a key_file setting names: `auto` is <ROS home>/e2dc.key (its folder created when
// missing), anything else is the path itself. False with *error when the ROS home cannot be made.
bool resolveKeyFile(const std::string& setting, std::string* path, std::string* error);

}  // namespace e2dc
