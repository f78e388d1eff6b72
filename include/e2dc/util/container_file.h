// The one container every e2dc file uses (checkpoints, weights files):
//   8-byte magic | u32 format version | u32 0 | u64 payload bytes | u64 FNV-1a of payload | payload
// Writing goes to `path.tmp`, is flushed to disk, then renamed over `path` (and the directory
// flushed), so a reader sees either the old file or the new one whole. ContainerStream writes a
// container of any size without holding its payload in memory. Reading refuses a wrong magic,
// another format version, a truncated or padded file and a checksum mismatch, each with its own
// message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "e2dc/util/binary_io.h"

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

// Writes `bytes` (a whole file) to path.tmp, fsyncs it, renames it to path and fsyncs the
// directory.
bool writeFileAtomically(const std::string& path, const std::vector<char>& bytes,
                         std::string* error);

// The steps of writeFileAtomically, for a set of files replaced together (train/checkpoint_set.h):
// every temporary written and flushed first, then the renames in an order of the caller's.
std::string temporaryPath(const std::string& path);  // path + ".tmp"
// Writes and fsyncs temporaryPath(path); on failure removes it. Nothing is renamed.
bool writeTemporary(const std::string& path, const std::vector<char>& bytes, std::string* error);
// Renames temporaryPath(path) over path (on failure the temporary is removed).
bool commitTemporary(const std::string& path, std::string* error);
// The directory part of a path ("." for a bare name) and an fsync of it, so that renames in it
// survive a power cut.
std::string directoryOf(const std::string& path);
bool syncDirectoryOf(const std::string& path, std::string* error);

// A container streamed to temporaryPath(path): open() writes a placeholder header, the payload
// goes out through payload() in chunks (its checksum and length kept as it passes), and finish()
// writes the real header at offset 0, fsyncs and closes. The temporary is complete then but not in
// place: commitTemporary(path) renames it. Destroyed unfinished, it removes the temporary.
class ContainerStream : public ByteSink {
 public:
  ContainerStream(const ContainerKind& kind, const std::string& path);
  ~ContainerStream() override;
  ContainerStream(const ContainerStream&) = delete;
  ContainerStream& operator=(const ContainerStream&) = delete;

  bool open(std::string* error);
  ByteWriter& payload() { return writer_; }
  bool finish(std::string* error);
  uint64_t payloadBytes() const { return bytes_; }
  uint64_t checksum() const { return hash_; }

  bool write(const char* data, size_t n) override;

 private:
  ContainerKind kind_;
  std::string tmp_;
  int fd_ = -1;
  uint64_t hash_ = kFnv1a64Start, bytes_ = 0;
  int errno_ = 0;  // of the first failed write
  ByteWriter writer_;
};

// Reads a whole file; refuses one larger than maxBytes before reading it.
bool readWholeFile(const std::string& path, size_t maxBytes, std::vector<char>* out,
                   std::string* error);

}  // namespace e2dc
