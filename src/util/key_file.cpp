#include "e2dc/util/key_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "e2dc/util/ros_home.h"

namespace e2dc {

namespace {

enum class Outcome { kDone, kMissing, kFailed };

const char kHex[] = "0123456789abcdef";

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string modeText(mode_t m) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(m & 07777));
  return buf;
}

// Parses one line of hex (an optional "\n" or "\r\n" at its end) into *out.
bool parseHexKey(const char* text, size_t size, Key* out, std::string* why) {
  if (size > 0 && text[size - 1] == '\n') --size;
  if (size > 0 && text[size - 1] == '\r') --size;
  if (size == 0) {
    *why = "is empty";
    return false;
  }
  for (size_t i = 0; i < size; ++i) {
    if (hexValue(text[i]) < 0) {
      *why = "has a character other than a hex digit at byte " + std::to_string(i) +
             " (one line of hex digits expected)";
      return false;
    }
  }
  if (size % 2 != 0) {
    *why = "has " + std::to_string(size) + " hex digits, an odd number (two per key byte)";
    return false;
  }
  const size_t bytes = size / 2;
  if (bytes < kMinKeyBytes || bytes > kMaxKeyBytes) {
    *why = "holds a " + std::to_string(bytes) + "-byte key; keys have " +
           std::to_string(kMinKeyBytes) + " to " + std::to_string(kMaxKeyBytes) + " bytes (" +
           std::to_string(2 * kMinKeyBytes) + " to " + std::to_string(2 * kMaxKeyBytes) +
           " hex digits)";
    return false;
  }
  out->bytes.resize(bytes);
  for (size_t i = 0; i < bytes; ++i)
    out->bytes[i] = static_cast<uint8_t>(hexValue(text[2 * i]) * 16 + hexValue(text[2 * i + 1]));
  return true;
}

Outcome readKey(const std::string& path, Key* key, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = "key file '" + path + "' " + why;
    return Outcome::kFailed;
  };
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) {
    if (errno == ENOENT) return Outcome::kMissing;
    return fail(std::string("cannot be opened: ") + std::strerror(errno));
  }
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    return fail(std::string("cannot be examined: ") + std::strerror(e));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return fail("is not a regular file (a directory, device, FIFO or socket)");
  }
  if (st.st_uid != ::geteuid()) {
    ::close(fd);
    return fail("is owned by uid " + std::to_string(st.st_uid) + ", not by this user (uid " +
                std::to_string(::geteuid()) + "); a key file must be the user's own");
  }
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    ::close(fd);
    return fail("is accessible by group or others (mode " + modeText(st.st_mode) +
                "); restrict it with: chmod 600 " + path);
  }
  // Room for more than the longest valid text, so that a somewhat long key is reported by size.
  char text[512];
  size_t have = 0;
  while (have < sizeof text) {
    const ssize_t n = ::read(fd, text + have, sizeof text - have);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      return fail(std::string("cannot be read: ") + std::strerror(e));
    }
    if (n == 0) break;
    have += static_cast<size_t>(n);
  }
  ::close(fd);
  if (have == sizeof text)
    return fail("is " + std::to_string(sizeof text) + " bytes or longer; one line of at most " +
                std::to_string(2 * kMaxKeyBytes) + " hex digits expected");
  std::string why;
  Key k;
  if (!parseHexKey(text, have, &k, &why)) return fail(why);
  *key = std::move(k);
  return Outcome::kDone;
}

bool writeAll(int fd, const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

// Writes a new key to a temporary file and links it to path. kDone also when another process
// linked its key first (the caller then reads that one).
Outcome createKey(const std::string& path, std::string* error) {
  uint8_t bytes[kNewKeyBytes];
  uint8_t suffix[8];
  std::string why;
  if (!randomBytes(bytes, sizeof bytes, &why) || !randomBytes(suffix, sizeof suffix, &why)) {
    if (error) *error = "key file '" + path + "' cannot be created: " + why;
    return Outcome::kFailed;
  }
  std::string text;
  for (uint8_t b : bytes) {
    text += kHex[b >> 4];
    text += kHex[b & 15];
  }
  text += '\n';
  // A name no other process (nor a stale file of a crashed one) has.
  std::string tmp = path + ".tmp." + std::to_string(::getpid()) + ".";
  for (uint8_t b : suffix) {
    tmp += kHex[b >> 4];
    tmp += kHex[b & 15];
  }
  auto fail = [&](const std::string& what, int e) {
    if (error)
      *error = "key file '" + path + "' cannot be created: " + what + ": " + std::strerror(e);
    return Outcome::kFailed;
  };
  // Mode 0600 from creation: the key is never readable by others, not even for a moment.
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0) return fail("cannot create '" + tmp + "'", errno);
  // The umask can only have removed bits; make it exactly 0600 so this user can read it back.
  if (::fchmod(fd, 0600) != 0 || !writeAll(fd, text) || ::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    return fail("cannot write '" + tmp + "'", e);
  }
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    return fail("cannot write '" + tmp + "'", e);
  }
  // link(), unlike rename(), never replaces an existing file: the first creator wins.
  const int linked = ::link(tmp.c_str(), path.c_str());
  const int e = errno;
  ::unlink(tmp.c_str());
  if (linked != 0 && e != EEXIST)
    return fail("cannot link '" + tmp + "' to it (the file system must support hard links)", e);
  if (linked == 0) {
    // Make the new directory entry durable too.
    const size_t slash = path.rfind('/');
    const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      ::fsync(dfd);
      ::close(dfd);
    }
  }
  return Outcome::kDone;
}

}  // namespace

bool loadOrCreateKey(const std::string& path, bool create, Key* key, std::string* error) {
  if (path.empty()) {
    if (error) *error = "key file: no path given";
    return false;
  }
  // A few rounds: a file that vanishes between being created and read (a dangling link at path
  // makes link() fail with EEXIST while open() finds nothing) must not loop forever.
  for (int round = 0; round < 3; ++round) {
    const Outcome r = readKey(path, key, error);
    if (r != Outcome::kMissing) return r == Outcome::kDone;
    if (!create) {
      if (error)
        *error = "key file '" + path +
                 "' does not exist (enable creating it, or write 64 random hex digits to it "
                 "with mode 0600)";
      return false;
    }
    if (createKey(path, error) == Outcome::kFailed) return false;
  }
  if (error)
    *error = "key file '" + path +
             "' cannot be read back after creating it (is it a dangling symbolic link?)";
  return false;
}

bool resolveKeyFile(const std::string& setting, std::string* path, std::string* error) {
  if (setting != kAutoKeyFile) {
    *path = setting;
    return true;
  }
  std::string home, why;
  if (!rosHome(&home, &why)) {
    if (error) *error = "key file '" + setting + "': " + why;
    return false;
  }
  *path = home + "/e2dc.key";
  return true;
}

}  // namespace e2dc
