#!/usr/bin/python3
"""Checks that every command the repository calls comes from a Debian package that
scripts/install_deps.sh installs, directly or as a dependency (Depends and Pre-Depends: the script
installs with --no-install-recommends), or from a package every Debian system has (Essential or
Priority required).

Where commands are read from:
- Makefile recipe lines and .ci/run and scripts/*.sh, as shell (pipelines, &&, ;, $(...), and
  wrappers such as timeout/exec/env/nohup are looked through);
- the shebang of every script under scripts/ and test/;
- subprocess/os.system calls in Python files and std::system/popen calls in C++ tests;
- launch-prefix attributes and nodes of other ROS packages in launch/ and test/ files;
- the documentation (README.md, CHANGELOG.md and docs/**/*.md): every line of a ```bash / ```sh /
  ```console block (in console blocks the lines after a "$ " prompt), and inline `code` whose first
  word is an installed program or a ROS tool.

A failure names the command, where it is used and the package that provides it (or that none is
installed here). Exit status 0 when all resolve, 1 otherwise.

  check_commands.py [--root DIR] [--without PKG ...] [--list]
--without drops packages from install_deps.sh's list (the test uses it to show the check fails).
"""
import argparse
import glob
import os
import re
import shlex
import subprocess
import sys

SYSTEM_PATH = ["/usr/sbin", "/usr/bin", "/sbin", "/bin"]

SHELL_WORDS = {
    # keywords
    "if", "then", "else", "elif", "fi", "for", "while", "until", "do", "done", "case", "esac", "in",
    "function", "select", "time", "{", "}", "[[", "]]", "!", "((", "))",
    # builtins
    ".", ":", "[", "alias", "bg", "bind", "break", "builtin", "cd", "command", "continue",
    "declare", "dirs", "disown", "echo", "enable", "eval", "exit", "export", "false", "fc", "fg",
    "getopts", "hash", "help", "history", "jobs", "let", "local", "logout", "mapfile", "popd",
    "printf", "pushd", "pwd", "read", "readarray", "readonly", "return", "set", "shift", "shopt",
    "source", "test", "times", "trap", "true", "type", "typeset", "ulimit", "umask", "unalias",
    "unset", "wait", "kill",
}
KEEP_START = {"if", "then", "else", "elif", "while", "until", "do", "time", "{", "!", "((", "}",
              "fi", "done", "esac"}
BUILTIN_WRAPPERS = {"exec", "command", "time"}
# Wrappers whose own command is checked and whose argument command is checked too; the value is
# the set of options that take an argument, and how many positional arguments precede the command.
WRAPPERS = {
    "exec": ({"-a"}, 0),
    "nohup": (set(), 0),
    "env": ({"-u", "-C", "-S"}, 0),
    "timeout": ({"-s", "-k", "--signal", "--kill-after"}, 1),
    "sudo": ({"-u", "-g"}, 0),
    "xvfb-run": ({"-a", "-s", "-n", "-f", "-e", "-p", "-w"}, 0),
    "nice": ({"-n"}, 0),
    "time": (set(), 0),
    "command": (set(), 0),
}
ROS_TOOL = re.compile(r"^(ros\w*|catkin\w*|rqt\w*)$")
NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_+.-]*$")


class Use:
    def __init__(self, cmd, where, strict=True):
        self.cmd, self.where, self.strict = cmd, where, strict


# ---------------------------------------------------------------------------------------------
# Reading commands out of shell text


def substitutions(line):
    """Returns (line with each $(...) and `...` replaced by a placeholder, [inner texts])."""
    inner = []
    line = re.sub(r"\$\(\((?:[^()]|\([^()]*\))*\)\)", "X", line)  # $(( arithmetic ))
    line = re.sub(r"\(\((?:[^()]|\([^()]*\))*\)\)", ":", line)  # (( arithmetic ))
    while True:
        m = re.search(r"\$\(([^()]*)\)", line)
        if not m:
            break
        if not m.group(1).startswith("("):  # $(( arithmetic )) has no command
            inner.append(m.group(1))
        line = line[: m.start()] + "X" + line[m.end():]
    for m in re.finditer(r"`([^`]*)`", line):
        inner.append(m.group(1))
    return re.sub(r"`[^`]*`", "X", line), inner


def shell_commands(text):
    """Yields (line number, command word) for a shell script (not the functions it defines)."""
    functions = set(re.findall(r"^\s*(?:function\s+)?([A-Za-z_][\w-]*)\s*\(\)", text, re.M))
    in_array = False
    heredoc = None
    lines = text.split("\n")
    n = 0
    while n < len(lines):
        start = n + 1
        line = lines[n].strip()
        n += 1
        while line.endswith("\\") and n < len(lines):
            line = line[:-1] + " " + lines[n].strip()
            n += 1
        if heredoc is not None:
            if line == heredoc:
                heredoc = None
            continue
        if in_array:
            if ")" in line:
                in_array = False
            continue
        if re.search(r"^\w+=\($", line) or (re.search(r"=\(", line) and ")" not in line):
            in_array = True
            continue
        m = re.search(r"<<-?\s*['\"]?(\w+)['\"]?", line)
        if m:
            heredoc = m.group(1)
        for c in line_commands(line):
            if c not in functions:
                yield start, c


def line_commands(line):
    line, inner = substitutions(line)
    for text in inner:
        yield from line_commands(text)
    try:
        lex = shlex.shlex(line, posix=True, punctuation_chars=";&|()<>")
        lex.whitespace_split = True
        lex.commenters = "#"
        tokens = list(lex)
    except ValueError:
        return
    start = True
    i = 0
    while i < len(tokens):
        t = tokens[i]
        i += 1
        if t and set(t) <= set(";&|()<>"):
            start = t not in ("<", ">", ">>", "<<", ">&", "<&")
            if not start:
                i += 1  # the redirection's target
            continue
        if not start:
            continue
        if re.match(r"^[A-Za-z_][A-Za-z0-9_]*(\[[^\]]*\])?\+?=", t):  # VAR=value prefix
            continue
        if re.match(r"^\$\{?\w+\}?$", t):  # $SUDO apt-get ...: the variable may be a wrapper
            continue
        if t in SHELL_WORDS and t not in WRAPPERS:
            # after a keyword such as then/do/! a command follows; after a builtin its arguments
            start = t in KEEP_START
            continue
        if t.endswith(")") or t.startswith("-"):  # a case pattern, an option left over
            start = False
            continue
        yield t
        start = False
        if t in WRAPPERS:
            with_arg, positional = WRAPPERS[t]
            while i < len(tokens):
                a = tokens[i]
                if a in with_arg:
                    i += 2
                elif a.startswith("-") or re.match(r"^[A-Za-z_]\w*=", a):
                    i += 1
                elif positional > 0:
                    positional -= 1
                    i += 1
                else:
                    break
            start = True


# ---------------------------------------------------------------------------------------------
# Where the repository calls commands


def read(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        return f.read()


def makefile_uses(root):
    path = os.path.join(root, "Makefile")
    if not os.path.exists(path):
        return
    text = read(path).replace("\\\n", " ")
    for n, line in enumerate(text.split("\n"), 1):
        if line.startswith("\t"):
            body = line.strip().lstrip("@-+").replace("$$", "$")
            body = re.sub(r"\$\([A-Z_]+\)", "VAR", body)  # make variables are paths here
            for c in line_commands(body):
                yield Use(c, "Makefile:%d" % n)


def shell_file_uses(path, rel):
    for n, c in shell_commands(read(path)):
        yield Use(c, "%s:%d" % (rel, n))


def shebang_uses(root):
    for path in sorted(glob.glob(os.path.join(root, "scripts", "*")) +
                       glob.glob(os.path.join(root, "test", "**", "*"), recursive=True) +
                       glob.glob(os.path.join(root, ".ci", "*"))):
        if not os.path.isfile(path):
            continue
        with open(path, "rb") as f:
            first = f.readline().decode("utf-8", "replace").strip()
        if first.startswith("#!"):
            words = first[2:].split()
            rel = os.path.relpath(path, root)
            if words:
                yield Use(words[0], rel + ":1 (shebang)")
                if os.path.basename(words[0]) == "env" and len(words) > 1:
                    yield Use(words[1], rel + ":1 (shebang)")


PY_CALL = re.compile(
    r"(?:subprocess\.(?:Popen|run|call|check_call|check_output)|os\.system|os\.popen)\(\s*"
    r"(\[\s*)?[rbf]?(['\"])(.*?)\2", re.S)
CPP_CALL = re.compile(r"\b(?:std::system|system|popen)\(\s*\"((?:[^\"\\]|\\.)*)\"")


def python_uses(root):
    for path in sorted(glob.glob(os.path.join(root, "scripts", "*.py")) +
                       glob.glob(os.path.join(root, "test", "**", "*.py"), recursive=True)):
        text = read(path)
        rel = os.path.relpath(path, root)
        for m in PY_CALL.finditer(text):
            n = text.count("\n", 0, m.start()) + 1
            if m.group(1):  # an argument list: its first element is the program
                yield Use(m.group(3), "%s:%d" % (rel, n))
            else:
                for c in line_commands(m.group(3)):
                    yield Use(c, "%s:%d" % (rel, n))


def cpp_uses(root):
    for path in sorted(glob.glob(os.path.join(root, "test", "**", "*.cpp"), recursive=True) +
                       glob.glob(os.path.join(root, "bench", "*.cpp"))):
        text = read(path)
        rel = os.path.relpath(path, root)
        for m in CPP_CALL.finditer(text):
            n = text.count("\n", 0, m.start()) + 1
            for c in line_commands(m.group(1).replace('\\"', '"')):
                yield Use(c, "%s:%d" % (rel, n))


def launch_uses(root, own_package):
    files = glob.glob(os.path.join(root, "launch", "**", "*.launch"), recursive=True)
    files += glob.glob(os.path.join(root, "test", "**", "*.test"), recursive=True)
    files += glob.glob(os.path.join(root, "test", "**", "*.launch"), recursive=True)
    for path in sorted(files):
        text = read(path)
        rel = os.path.relpath(path, root)
        for m in re.finditer(r'launch-prefix\s*=\s*"([^"]*)"', text):
            n = text.count("\n", 0, m.start()) + 1
            for c in line_commands(m.group(1)):
                yield Use(c, "%s:%d" % (rel, n))
        for m in re.finditer(r"<(?:node|test)\b([^>]*)>", text):
            attrs = dict(re.findall(r'(\w+)\s*=\s*"([^"]*)"', m.group(1)))
            pkg, typ = attrs.get("pkg"), attrs.get("type")
            if pkg and typ and pkg != own_package and "$(" not in pkg + typ:
                n = text.count("\n", 0, m.start()) + 1
                yield Use("ros:%s/%s" % (pkg, typ), "%s:%d" % (rel, n))


def doc_files(root):
    """The documentation's markdown files, relative to root."""
    paths = [os.path.join(root, "README.md"), os.path.join(root, "CHANGELOG.md")]
    paths += sorted(glob.glob(os.path.join(root, "docs", "**", "*.md"), recursive=True))
    return [os.path.relpath(p, root) for p in paths if os.path.isfile(p)]


def doc_uses(root):
    for rel in doc_files(root):
        yield from markdown_uses(os.path.join(root, rel), rel)


def markdown_uses(path, rel):
    lines = read(path).split("\n")
    fence = None
    block = []
    for n, line in enumerate(lines, 1):
        m = re.match(r"^\s*```\s*(\w*)", line)
        if m:
            if fence is None:
                fence, block = m.group(1), []
            else:
                if fence in ("bash", "sh", "shell", "console"):
                    yield from markdown_block(block, fence, rel)
                fence = None
            continue
        if fence is not None:
            block.append((n, line))
            continue
        for span in re.findall(r"`([^`]+)`", line):
            if len(span.split()) < 2:
                continue  # a lone word is a name (a package, a key), not a command line
            for c in line_commands(span):
                yield Use(c, "%s:%d" % (rel, n), strict=False)


def markdown_block(block, fence, rel):
    joined = []
    for n, line in block:
        if joined and joined[-1][1].endswith("\\"):
            joined[-1] = (joined[-1][0], joined[-1][1][:-1] + " " + line)
        else:
            joined.append((n, line))
    for n, line in joined:
        s = line.strip()
        if fence == "console":
            if not s.startswith("$ "):
                continue
            s = s[2:]
        elif s.startswith("$ "):
            s = s[2:]
        for c in line_commands(s):
            yield Use(c, "%s:%d" % (rel, n))


def all_uses(root):
    yield from makefile_uses(root)
    for path in sorted(glob.glob(os.path.join(root, "scripts", "*.sh")) +
                       glob.glob(os.path.join(root, "test", "**", "*.sh"), recursive=True) +
                       [os.path.join(root, ".ci", "run")]):
        if os.path.exists(path):
            yield from shell_file_uses(path, os.path.relpath(path, root))
    yield from shebang_uses(root)
    yield from python_uses(root)
    yield from cpp_uses(root)
    yield from launch_uses(root, package_name(root))
    yield from doc_uses(root)


def package_name(root):
    m = re.search(r"<name>\s*([^<\s]+)\s*</name>", read(os.path.join(root, "package.xml")))
    return m.group(1) if m else ""


# ---------------------------------------------------------------------------------------------
# Packages


def listed_packages(root):
    text = read(os.path.join(root, "scripts", "install_deps.sh"))
    m = re.search(r"^pkgs=\((.*?)^\)", text, re.S | re.M)
    if not m:
        sys.exit("check_commands: no pkgs=( ... ) list in scripts/install_deps.sh")
    body = re.sub(r"#.*", "", m.group(1))
    return body.split()


def installed_packages():
    fmt = "${Package}\t${db:Status-Abbrev}\t${Essential}\t${Priority}\t${Pre-Depends}\t${Depends}\t${Provides}\n"
    out = subprocess.run(["dpkg-query", "-W", "-f=" + fmt], capture_output=True, text=True,
                         check=True).stdout
    pkgs, provides = {}, {}
    for line in out.splitlines():
        f = line.split("\t")
        if len(f) < 7 or not f[1].startswith("ii"):
            continue
        name = f[0]
        pkgs[name] = {"base": f[2] == "yes" or f[3] == "required", "deps": f[4] + "," + f[5]}
        for p in f[6].split(","):
            p = p.strip().split(" ")[0]
            if p:
                provides.setdefault(p, []).append(name)
    return pkgs, provides


def closure(roots, pkgs, provides):
    def resolve(name):
        name = name.split(":")[0]
        if name in pkgs:
            return [name]
        return provides.get(name, [])

    seen = set()
    todo = [p for r in roots for p in resolve(r)]
    while todo:
        p = todo.pop()
        if p in seen:
            continue
        seen.add(p)
        for group in pkgs[p]["deps"].split(","):
            for alt in group.split("|"):
                alt = alt.strip().split(" ")[0]
                if not alt:
                    continue
                found = resolve(alt)
                if found:
                    todo.extend(found)
                    break
    return seen


def owners(path):
    """Debian packages owning path (tries the /usr-merged twin and the resolved link too)."""
    candidates = [path, os.path.realpath(path)]
    for c in list(candidates):
        for a, b in (("/usr/bin/", "/bin/"), ("/usr/sbin/", "/sbin/")):
            if c.startswith(a):
                candidates.append(b + c[len(a):])
            elif c.startswith(b):
                candidates.append(a + c[len(b):])
    found = []
    for c in dict.fromkeys(candidates):
        r = subprocess.run(["dpkg-query", "-S", c], capture_output=True, text=True)
        if r.returncode == 0:
            for line in r.stdout.splitlines():
                if line.startswith("diversion "):
                    continue
                found += [p.strip().split(":")[0] for p in line.split(": ")[0].split(",")]
    return list(dict.fromkeys(found))


def locate(cmd):
    """The file a command name runs on a Debian system PATH, or None."""
    if cmd.startswith("ros:"):
        pkg, typ = cmd[4:].split("/", 1)
        for base in ("/usr/lib", "/usr/share", "/usr/libexec"):
            hits = glob.glob(os.path.join(base, pkg, "**", typ), recursive=True)
            hits = [h for h in hits if os.path.isfile(h) and os.access(h, os.X_OK)]
            if hits:
                return hits[0]
        return None
    if cmd.startswith("/"):
        return cmd if os.path.exists(cmd) else None
    for d in SYSTEM_PATH:
        p = os.path.join(d, cmd)
        if os.path.isfile(p) and os.access(p, os.X_OK):
            return p
    return None


def is_project_program(cmd, root):
    """A program this repository builds or ships (not a system command)."""
    if "/" in cmd and not cmd.startswith("/"):
        return True
    base = os.path.basename(cmd)
    if base.startswith("e2dc_") or base.endswith("_node"):
        return True
    return any(os.path.exists(os.path.join(root, d, base)) for d in ("scripts", "test/ros", "."))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--without", action="append", default=[],
                    help="drop this package from install_deps.sh's list")
    ap.add_argument("--list", action="store_true", help="print every command and its package")
    args = ap.parse_args()
    root = args.root

    listed = [p for p in listed_packages(root) if p not in args.without]
    pkgs, provides = installed_packages()
    missing = [p for p in listed if p.split(":")[0] not in pkgs and p not in provides]
    base = {p for p, v in pkgs.items() if v["base"]}
    have = closure(listed, pkgs, provides) | closure(sorted(base), pkgs, provides)

    problems = []
    for p in missing:
        problems.append("scripts/install_deps.sh lists %s, which is not installed here "
                        "(run make deps)" % p)
    checked = {}
    counted = set()
    for use in all_uses(root):
        cmd = use.cmd
        if cmd.startswith("$") or cmd in SHELL_WORDS or cmd in BUILTIN_WRAPPERS:
            continue
        if not cmd.startswith("ros:") and not cmd.startswith("/") and not NAME.match(cmd):
            continue
        if not cmd.startswith("ros:") and is_project_program(cmd, root):
            continue
        key = cmd
        if key not in checked:
            exe = locate(cmd)
            own = owners(exe) if exe else []
            checked[key] = (exe, own)
        exe, own = checked[key]
        if not use.strict and not exe and not ROS_TOOL.match(cmd):
            continue  # inline documentation text that is not a program name
        counted.add(cmd)
        if args.list:
            print("%-24s %-40s %s" % (cmd, ",".join(own) or "-", use.where))
        if not exe:
            problems.append("`%s` (%s) is not installed on this machine from any Debian package; "
                            "add the package that provides it to scripts/install_deps.sh" %
                            (cmd, use.where))
        elif not own:
            problems.append("`%s` (%s) resolves to %s, which no Debian package owns" %
                            (cmd, use.where, exe))
        elif not any(o in have for o in own):
            problems.append("`%s` (%s) comes from the Debian package %s, which "
                            "scripts/install_deps.sh does not install (directly or as a "
                            "dependency): add %s to its list" %
                            (cmd, use.where, " or ".join(own), own[0]))
    for p in dict.fromkeys(problems):
        print("check_commands: " + p)
    ncmd = len(counted)
    if problems:
        print("check_commands: FAILED: %d problem(s) among %d commands" %
              (len(set(problems)), ncmd))
        return 1
    print("check_commands: all %d commands the repository calls come from packages "
          "install_deps.sh installs" % ncmd)
    return 0


if __name__ == "__main__":
    sys.exit(main())
