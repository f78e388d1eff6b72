/* LD_PRELOAD shim: sockets bound to "any address" are bound to the node's ROS address instead.
 *
 * roscpp's XML-RPC server binds INADDR_ANY whatever ROS_IP says, so anyone who reaches the machine
 * can call a node's XML-RPC API (shutdown included). Preloaded into a node, this makes every
 * bind() to INADDR_ANY (AF_INET) or in6addr_any (AF_INET6) a bind to the address the node
 * advertises, so the node listens only where the user asked. docs/security.md, "Listening sockets".
 *
 * The address, read once when the library is loaded, as ROS reads it (roscpp and rospy prefer
 * ROS_HOSTNAME to ROS_IP, so that is what the node advertises):
 *   ROS_HOSTNAME, when set and not empty: an IPv4 literal, or "localhost" (127.0.0.1); a name is
 *     not resolved (the answer may change, and a lookup inside bind() could block);
 *   else ROS_IP, when set and not empty: an IPv4 literal;
 *   else none, and binds are left alone: without an address the node advertises its host name,
 *     which may be reached on any interface.
 * An address that is set but not usable is reported once on stderr, at the first bind it leaves
 * alone; binds are then left alone, as without the shim.
 *
 * Rewritten binds:
 *   AF_INET to INADDR_ANY -> the address.
 *   AF_INET6 to in6addr_any -> the address v4-mapped (::ffff:a.b.c.d): the socket then takes IPv4
 *     connections to that address only and no IPv6 at all. An IPV6_V6ONLY socket cannot bind a
 *     v4-mapped address: that bind fails (EADDRNOTAVAIL or EINVAL) and is reported on stderr,
 *     rather than opened on every IPv6 address.
 *   AF_INET to 127.0.0.1 when the address is another 127/8 address -> the address. roscpp binds its
 *     TCPROS and UDPROS servers to INADDR_LOOPBACK whenever its address is in 127/8 and then
 *     advertises an address it cannot be reached at; the move stays on the loopback interface.
 * Every other bind (a specific address, another family, a port only) is passed through unchanged.
 * The port is always kept.
 *
 * Plain C and libc only, so that it can be preloaded into any program (roscpp and rospy nodes,
 * nice, shells). Programs that do not call libc's bind() (statically linked ones) are not covered.
 */
#define _GNU_SOURCE
#include <arpa/inet.h>
#include <dlfcn.h>
#include <errno.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>

typedef int (*bind_fn)(int, const struct sockaddr*, socklen_t);

static bind_fn real_bind;
static int have_address;          /* a usable IPv4 address was found */
static struct in_addr address;    /* ... it (network order) */
static const char* unusable_name; /* the variable that was set but not usable, or NULL */
static const char* unusable_value;
static int reported; /* the unusable-address line was printed */

/* Runs when the library is loaded, before main() and before any other thread exists. */
__attribute__((constructor)) static void init(void) {
  real_bind = (bind_fn)dlsym(RTLD_NEXT, "bind");
  const char* name = "ROS_HOSTNAME";
  const char* value = getenv(name);
  if (value == NULL || value[0] == '\0') {
    name = "ROS_IP";
    value = getenv(name);
  }
  if (value == NULL || value[0] == '\0') return;
  if (strcmp(value, "localhost") == 0) value = "127.0.0.1";
  if (inet_pton(AF_INET, value, &address) == 1) {
    have_address = 1;
  } else {
    unusable_name = name;
    unusable_value = value;
  }
}

static void report_unusable(void) {
  if (unusable_name == NULL || __atomic_exchange_n(&reported, 1, __ATOMIC_RELAXED)) return;
  fprintf(stderr,
          "bind_to_ros_ip: %s=%s is not an IPv4 address (or localhost); binds to any address are "
          "left alone, so this process listens on every interface\n",
          unusable_name, unusable_value);
}

int bind(int fd, const struct sockaddr* addr, socklen_t len) {
  if (real_bind == NULL) {
    errno = ENOSYS;
    return -1;
  }
  if (addr == NULL) return real_bind(fd, addr, len);

  if (addr->sa_family == AF_INET && len >= sizeof(struct sockaddr_in)) {
    struct sockaddr_in in4;
    memcpy(&in4, addr, sizeof in4);
    int any = in4.sin_addr.s_addr == htonl(INADDR_ANY);
    int loopback = in4.sin_addr.s_addr == htonl(INADDR_LOOPBACK) && have_address &&
                   (ntohl(address.s_addr) >> 24) == 127;
    if (any && !have_address) report_unusable();
    if ((any && have_address) || loopback) {
      in4.sin_addr = address;
      return real_bind(fd, (const struct sockaddr*)&in4, sizeof in4);
    }
  } else if (addr->sa_family == AF_INET6 && len >= sizeof(struct sockaddr_in6)) {
    struct sockaddr_in6 in6;
    memcpy(&in6, addr, sizeof in6);
    if (IN6_IS_ADDR_UNSPECIFIED(&in6.sin6_addr)) {
      if (!have_address) {
        report_unusable();
      } else {
        memset(&in6.sin6_addr, 0, sizeof in6.sin6_addr);
        in6.sin6_addr.s6_addr[10] = 0xff;
        in6.sin6_addr.s6_addr[11] = 0xff;
        memcpy(&in6.sin6_addr.s6_addr[12], &address, 4);
        int rc = real_bind(fd, (const struct sockaddr*)&in6, sizeof in6);
        if (rc != 0) {
          int saved = errno;
          char text[INET_ADDRSTRLEN];
          inet_ntop(AF_INET, &address, text, sizeof text);
          fprintf(stderr,
                  "bind_to_ros_ip: an IPv6 bind to any address, moved to ::ffff:%s, "
                  "failed: %s\n",
                  text, strerror(saved));
          errno = saved;
        }
        return rc;
      }
    }
  }
  return real_bind(fd, addr, len);
}
