#!/usr/bin/python3
"""Counts the JUnit results catkin wrote and ends with the line `N passed, N failed`.

Exits non-zero when any test failed or errored, or when no test ran at all.
"""
import glob
import os
import sys
import xml.etree.ElementTree as ET


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "build/.ws/build/test_results"
    passed = failed = skipped = 0
    failures = []
    files = sorted(glob.glob(os.path.join(root, "**", "*.xml"), recursive=True))
    for path in files:
        try:
            tree = ET.parse(path)
        except ET.ParseError as exc:
            failed += 1
            failures.append("%s: unreadable result file (%s)" % (path, exc))
            continue
        for case in tree.iter("testcase"):
            name = "%s.%s" % (case.get("classname", "?"), case.get("name", "?"))
            if case.find("failure") is not None or case.find("error") is not None:
                failed += 1
                failures.append("%s (%s)" % (name, os.path.basename(path)))
            elif case.find("skipped") is not None or case.get("status") == "notrun":
                skipped += 1
            else:
                passed += 1
    print("test result files: %d" % len(files))
    for f in failures:
        print("FAILED: " + f)
    line = "%d passed, %d failed" % (passed, failed)
    if skipped:
        line += ", %d skipped" % skipped
    print(line)
    return 0 if failed == 0 and passed > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
