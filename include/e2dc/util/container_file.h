// The one container every e2dc file uses (checkpoints, weights files):
//   8-byte magic | u32 format version | u32 0 | u64 payload bytes | u64 FNV-1a of payload | payload
// Writing goes to `path.tmp`, is flushed to disk, then renamed over `path`, so a reader sees either
// the old file or the new one whole. Reading refuses a wrong magic, another format version, a
// truncated or padded file and a checksum mismatch, each with its own message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace e2dc {

struct ContainerKind {
  const char* magic;  // exactly 8 characters
  uint32_t format;    // the version this build writes and reads
  const char* what;   // "checkpoint", "weights file": for messages
};

constexpr size_t kContainerHeaderBytes = 8 + 4 + 4 + 8 + 8;

// The header for a payload of `size` bytes, followed by the payload.
std::vector<char> encodeContainer(const ContainerKind& kind, const char* payload, size_t size);
// Checks a whole container in memory; *payload / *size point into `data` on success.
bool decodeContainer(const ContainerKind& kind, const char* data, size_t size, const char** payload,
                     size_t* payloadSize, std::string* error);

// Writes `bytes` (a whole file) to path.tmp, fsyncs it and renames it to path.
bool writeFileAtomically(const std::string& path, const std::vector<char>& bytes,
                         std::string* error);
// Reads a whole file; refuses one larger than maxBytes before reading it.
bool readWholeFile(const std::string& path, size_t maxBytes, std::vector<char>* out,
                   std::string* error);

}  // namespace e2dc
