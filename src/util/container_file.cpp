#include "e2dc/util/container_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "e2dc/util/binary_io.h"

namespace e2dc {

std::vector<char> encodeContainer(const ContainerKind& kind, const char* payload, size_t size) {
  ByteWriter w;
  for (int i = 0; i < 8; ++i) w.put(kind.magic[i]);
  w.put<uint32_t>(kind.format);
  w.put<uint32_t>(0);
  w.put<uint64_t>(size);
  w.put<uint64_t>(fnv1a64(payload, size));
  std::vector<char> out = std::move(w.bytes());
  out.insert(out.end(), payload, payload + size);
  return out;
}

bool decodeContainer(const ContainerKind& kind, const char* data, size_t size, const char** payload,
                     size_t* payloadSize, std::string* error) {
  auto fail = [&](const std::string& s) {
    if (error) *error = s;
    return false;
  };
  if (size < kContainerHeaderBytes)
    return fail("truncated: " + std::to_string(size) + " bytes is shorter than the header");
  if (std::memcmp(data, kind.magic, 8) != 0)
    return fail(std::string("not an e2dc ") + kind.what + " (bad magic)");
  ByteReader h(data + 8, kContainerHeaderBytes - 8);
  uint32_t version = 0, reserved = 0;
  uint64_t bytes = 0, checksum = 0;
  h.get(&version);
  h.get(&reserved);
  h.get(&bytes);
  h.get(&checksum);
  if (version != kind.format)
    return fail("format version " + std::to_string(version) + ", this build reads version " +
                std::to_string(kind.format));
  const size_t have = size - kContainerHeaderBytes;
  if (bytes != have)
    return fail((bytes > have ? "truncated: header promises " : "corrupt: header promises ") +
                std::to_string(bytes) + " payload bytes, file has " + std::to_string(have));
  if (fnv1a64(data + kContainerHeaderBytes, have) != checksum)
    return fail("corrupt: checksum mismatch");
  *payload = data + kContainerHeaderBytes;
  *payloadSize = have;
  return true;
}

bool writeFileAtomically(const std::string& path, const std::vector<char>& bytes,
                         std::string* error) {
  const std::string tmp = path + ".tmp";
  auto fail = [&](const std::string& what) {
    if (error) *error = what + " '" + tmp + "': " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (error) *error = "cannot write '" + tmp + "': " + std::strerror(errno);
    return false;
  }
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      return fail("writing");
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    return fail("flushing");
  }
  if (::close(fd) != 0) return fail("closing");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = "cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

bool readWholeFile(const std::string& path, size_t maxBytes, std::vector<char>* out,
                   std::string* error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (error) *error = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    if (error) *error = "not a regular file";
    return false;
  }
  if (static_cast<uint64_t>(st.st_size) > maxBytes) {
    ::close(fd);
    if (error)
      *error = std::to_string(st.st_size) + " bytes is larger than the limit of " +
               std::to_string(maxBytes);
    return false;
  }
  out->resize(static_cast<size_t>(st.st_size));
  size_t done = 0;
  while (done < out->size()) {
    const ssize_t n = ::read(fd, out->data() + done, out->size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  ::close(fd);
  if (done != out->size()) {
    if (error) *error = "short read (the file changed while being read?)";
    return false;
  }
  return true;
}

}  // namespace e2dc
