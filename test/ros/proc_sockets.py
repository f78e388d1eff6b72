"""The listening sockets of processes, from /proc (no ROS): which process listens where, for the
tests that check every socket of a stack is on the asked address (test/ros/sockets_test.py,
scripts/readme_recipes_test.py)."""
import ipaddress
import os
import socket

SHIM = "libe2dc_bind_to_ros_ip.so"


def _ipv4(hex8):
    return socket.inet_ntop(socket.AF_INET, bytes.fromhex(hex8)[::-1])


def _ipv6(hex32):
    raw = b"".join(bytes.fromhex(hex32[i:i + 8])[::-1] for i in range(0, 32, 8))
    return socket.inet_ntop(socket.AF_INET6, raw)


def listening_sockets():
    """{inode: (protocol, address, port)}: TCP sockets listening, UDP sockets bound, unconnected."""
    found = {}
    for proto, state, parse in (("tcp", "0A", _ipv4), ("tcp6", "0A", _ipv6),
                                ("udp", "07", _ipv4), ("udp6", "07", _ipv6)):
        try:
            with open("/proc/net/" + proto) as f:
                lines = f.readlines()[1:]
        except FileNotFoundError:  # no IPv6 in this kernel
            continue
        for line in lines:
            fields = line.split()
            local, remote, st, inode = fields[1], fields[2], fields[3], int(fields[9])
            if st != state or inode == 0:
                continue
            if proto.startswith("udp") and int(remote.split(":")[1], 16) != 0:
                continue  # connected: it takes datagrams from its peer only
            host, port = local.split(":")
            found[inode] = (proto, parse(host), int(port, 16))
    return found


def socket_inodes(pid):
    inodes = set()
    try:
        for fd in os.listdir("/proc/%d/fd" % pid):
            try:
                link = os.readlink("/proc/%d/fd/%s" % (pid, fd))
            except OSError:
                continue
            if link.startswith("socket:["):
                inodes.add(int(link[8:-1]))
    except OSError:  # gone meanwhile
        pass
    return inodes


def children():
    """{pid: [child pids]} of every process now."""
    kids = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % entry) as f:
                stat = f.read()
        except OSError:
            continue
        ppid = int(stat[stat.rindex(")") + 2:].split()[1])
        kids.setdefault(ppid, []).append(int(entry))
    return kids


def descendants(pid):
    kids, out, todo = children(), [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo.extend(kids.get(p, []))
    return out


def environ(pid):
    try:
        with open("/proc/%d/environ" % pid, "rb") as f:
            items = f.read().split(b"\0")
    except OSError:
        return {}
    return dict(i.decode(errors="replace").split("=", 1) for i in items if b"=" in i)


def command(pid):
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as f:
            argv = [a.decode(errors="replace") for a in f.read().split(b"\0") if a]
    except OSError:
        return "?"
    # Python programs: name the script, not the interpreter.
    if len(argv) > 1 and os.path.basename(argv[0]).startswith("python"):
        argv = argv[1:]
    return os.path.basename(argv[0]) if argv else "?"


def maps_shim(pid):
    try:
        with open("/proc/%d/maps" % pid) as f:
            return SHIM in f.read()
    except OSError:
        return False


def ros_address(env):
    """The address ROS takes from an environment (ROS_HOSTNAME before ROS_IP), as an IP literal,
    or None (unset, or a host name)."""
    value = env.get("ROS_HOSTNAME") or env.get("ROS_IP")
    if value == "localhost":
        return "127.0.0.1"
    try:
        return str(ipaddress.ip_address(value)) if value else None
    except ValueError:
        return None


def unmapped(address):
    """An address as an ipaddress object, a v4-mapped IPv6 address (::ffff:a.b.c.d) as IPv4."""
    ip = ipaddress.ip_address(address)
    return ip.ipv4_mapped if ip.version == 6 and ip.ipv4_mapped is not None else ip


def same_address(bound, wanted):
    return unmapped(bound) == unmapped(wanted)


def is_loopback(address):
    return unmapped(address).is_loopback
