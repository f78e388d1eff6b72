#include "e2dc/util/container_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "e2dc/util/binary_io.h"

namespace e2dc {

namespace {

std::vector<char> header(const ContainerKind& kind, uint64_t size, uint64_t checksum) {
  ByteWriter w;
  for (int i = 0; i < 8; ++i) w.put(kind.magic[i]);
  w.put<uint32_t>(kind.format);
  w.put<uint32_t>(0);
  w.put<uint64_t>(size);
  w.put<uint64_t>(checksum);
  return std::move(w.bytes());
}

// write(2) until done; false with errno set.
bool writeAll(int fd, const char* p, size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      if (k == 0) errno = EIO;
      return false;
    }
    p += k;
    n -= static_cast<size_t>(k);
  }
  return true;
}

std::string why(const std::string& what, const std::string& path, int err) {
  return what + " '" + path + "': " + std::strerror(err);
}

}  // namespace

std::vector<char> encodeContainer(const ContainerKind& kind, const char* payload, size_t size) {
  std::vector<char> out = header(kind, size, fnv1a64(payload, size));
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

std::string temporaryPath(const std::string& path) {
  return path + ".tmp";
}

std::string directoryOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

bool writeTemporary(const std::string& path, const std::vector<char>& bytes, std::string* error) {
  const std::string tmp = temporaryPath(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (error) *error = why("cannot write", tmp, errno);
    return false;
  }
  const char* step = "writing";
  bool ok = writeAll(fd, bytes.data(), bytes.size());
  if (ok) {
    step = "flushing";
    ok = ::fsync(fd) == 0;
  }
  int err = ok ? 0 : errno;
  if (::close(fd) != 0 && ok) {
    ok = false;
    step = "closing";
    err = errno;
  }
  if (!ok) {
    if (error) *error = why(step, tmp, err);
    std::remove(tmp.c_str());
  }
  return ok;
}

bool commitTemporary(const std::string& path, std::string* error) {
  const std::string tmp = temporaryPath(path);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = "cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

bool syncDirectoryOf(const std::string& path, std::string* error) {
  const std::string dir = directoryOf(path);
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (error) *error = why("cannot flush the directory", dir, errno);
    if (fd >= 0) ::close(fd);
    return false;
  }
  ::close(fd);
  return true;
}

bool writeFileAtomically(const std::string& path, const std::vector<char>& bytes,
                         std::string* error) {
  return writeTemporary(path, bytes, error) && commitTemporary(path, error) &&
         syncDirectoryOf(path, error);
}

ContainerStream::ContainerStream(const ContainerKind& kind, const std::string& path)
    : kind_(kind), tmp_(temporaryPath(path)), writer_(this) {}

ContainerStream::~ContainerStream() {
  if (fd_ < 0) return;  // finished, or never opened
  ::close(fd_);
  std::remove(tmp_.c_str());
}

bool ContainerStream::open(std::string* error) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    if (error) *error = why("cannot write", tmp_, errno);
    return false;
  }
  const std::vector<char> placeholder(kContainerHeaderBytes, 0);
  if (!writeAll(fd_, placeholder.data(), placeholder.size())) {
    if (error) *error = why("writing", tmp_, errno);
    return false;
  }
  return true;
}

bool ContainerStream::write(const char* data, size_t n) {
  if (fd_ < 0 || errno_ != 0) return false;
  hash_ = fnv1a64(data, n, hash_);
  bytes_ += n;
  if (writeAll(fd_, data, n)) return true;
  errno_ = errno;
  return false;
}

bool ContainerStream::finish(std::string* error) {
  auto fail = [&](const char* what, int err) {
    if (error) *error = why(what, tmp_, err);
    return false;
  };
  if (fd_ < 0) return fail("not open", EBADF);
  if (!writer_.flush() || errno_ != 0) return fail("writing", errno_ ? errno_ : EIO);
  const std::vector<char> h = header(kind_, bytes_, hash_);
  size_t done = 0;
  while (done < h.size()) {
    const ssize_t k = ::pwrite(fd_, h.data() + done, h.size() - done, static_cast<off_t>(done));
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return fail("writing the header of", k == 0 ? EIO : errno);
    done += static_cast<size_t>(k);
  }
  if (::fsync(fd_) != 0) return fail("flushing", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int err = errno;
    std::remove(tmp_.c_str());
    return fail("closing", err);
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
