#!/usr/bin/python3
"""Counts the JUnit results catkin wrote and ends with the line `N passed, N failed`.

A test case with a <failure> or <error> is failed. A test suite whose errors and failures
attributes count more than its test cases show is failed by the difference: rosunit writes a
failing setUpClass (or an import error) as errors="1" on a suite with no test case at all, and
the rostest wrapper around it still passes. A suite that ran no test case is failed too.
Exits non-zero when any test failed or errored, or when no test ran at all.
`test_summary.py --self-test` checks these rules on written examples.
"""
import glob
import os
import sys
import tempfile
import xml.etree.ElementTree as ET


def count(root):
    """(passed, failed, skipped, failure descriptions, files) of the JUnit files under root."""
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
        for suite in tree.iter("testsuite"):
            cases = suite.findall("testcase")
            bad = 0
            for case in cases:
                name = "%s.%s" % (case.get("classname", "?"), case.get("name", "?"))
                if case.find("failure") is not None or case.find("error") is not None:
                    bad += 1
                    failures.append("%s (%s)" % (name, os.path.basename(path)))
                elif case.find("skipped") is not None or case.get("status") == "notrun":
                    skipped += 1
                else:
                    passed += 1
            failed += bad
            try:
                declared = int(suite.get("errors") or 0) + int(suite.get("failures") or 0)
            except ValueError:
                declared = bad + 1  # attributes that are not counts: refuse the file
            outside = declared - bad
            has_children = suite.find("testsuite") is not None
            if outside > 0 and not has_children:
                failed += outside
                failures.append("%s: %d error(s) or failure(s) outside any test case (a "
                                "setUpClass, fixture or import that failed: see the test's log)"
                                % (os.path.basename(path), outside))
            elif not cases and not has_children and outside <= 0:
                failed += 1
                failures.append("%s: suite '%s' ran no test case" % (
                    os.path.basename(path), suite.get("name", "?")))
    return passed, failed, skipped, failures, files


def self_test():
    ok = True
    examples = {
        # rosunit's file for a setUpClass that raised, and the rostest wrapper that passed.
        "rosunit-hosts.xml": '<testsuite errors="1" failures="0" name="s" tests="0"/>',
        "rostest-hosts.xml": '<testsuite errors="0" failures="0" name="s" tests="1">'
                             '<testcase classname="rostest.runner.RosTest" name="testhosts"/>'
                             '</testsuite>',
        # gtest's: suites inside a root suite-of-suites, one failure and one skip.
        "gtest.xml": '<testsuites tests="3" failures="1" errors="0">'
                     '<testsuite name="A" tests="3" failures="1" errors="0">'
                     '<testcase classname="A" name="x"/>'
                     '<testcase classname="A" name="y"><failure message="m"/></testcase>'
                     '<testcase classname="A" name="z" status="notrun"/>'
                     '</testsuite></testsuites>',
        "empty.xml": '<testsuite errors="0" failures="0" name="nothing" tests="0"/>',
    }
    with tempfile.TemporaryDirectory() as d:
        for name, text in examples.items():
            with open(os.path.join(d, name), "w") as f:
                f.write('<?xml version="1.0" encoding="utf-8"?>' + text)
        passed, failed, skipped, failures, _ = count(d)
    for cond, what in (
            ((passed, failed, skipped) == (2, 3, 1), "2 passed, 3 failed, 1 skipped: got %s"
             % ((passed, failed, skipped),)),
            (any("rosunit-hosts.xml: 1 error(s) or failure(s) outside" in f for f in failures),
             "the setUpClass error is named"),
            (any("A.y (gtest.xml)" in f for f in failures), "the gtest failure is named"),
            (any("'nothing' ran no test case" in f for f in failures),
             "the suite without a test case is named")):
        print("%s: %s" % ("ok  " if cond else "FAIL", what))
        ok = ok and cond
    return ok


def main():
    if sys.argv[1:] == ["--self-test"]:
        return 0 if self_test() else 1
    root = sys.argv[1] if len(sys.argv) > 1 else "build/.ws/build/test_results"
    passed, failed, skipped, failures, files = count(root)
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
