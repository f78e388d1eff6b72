#!/usr/bin/python3
"""The study's SLURM backend against a real one-node SLURM (scripts/slurm_local.sh), for
`make test`:

1. same_report: a small study (cart-pole, sac and e2dc, seeds 0 and 1, small networks) through
   `study.py --backend slurm --wait` gives the report the local runner gives for the same study
   (every table; only the header, which names the backend, differs).
2. requeue: a longer run, signalled with `scancel --batch --signal=TERM` while it trains, is
   requeued by its element, resumes from the checkpoint it wrote, and ends with the CSV of an
   uninterrupted run (every column but the wall time).
3. failing_element: a run whose task library does not exist is reported failed with its log,
   and the others of its array finish.
The daemons are stopped and their folder removed at the end, also when a case fails. SLURM holds
a requeued job for about a minute and a half before it starts again; the test releases it at once
(`scontrol update starttime=now`). Results: DIR/slurm_study.xml (JUnit, scripts/test_summary.py
counts it), logs in DIR/slurm_study/.
    scripts/slurm_study_test.py [DIR]
"""
import csv
import glob
import os
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "build", ".ws", "devel", "lib", "e2dc")
SMALL = ["--tasks", "cartpole", "--steps", "800",
         "--set", "warmup_steps=300,eval_every=200,eval_episodes=2,hidden=8,batch_size=16,"
                  "threads=1,replay_capacity=2000,checkpoint_every_updates=100",
         "--set-for", "e2dc:embed_dim=4,num_quantiles=4,summary_quantiles=4,target_quantiles=2,"
                      "target_actions=2,ucb_candidates=3",
         "--no-dist-match", "--bootstrap-reps", "200"]


def sh(cmd, env, timeout=600, log=None):
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    if log:
        with open(log, "a") as f:
            f.write("$ %s\n%s%s(exit %d)\n" % (" ".join(cmd), p.stdout, p.stderr, p.returncode))
    return p


def study(env, out, work, extra, log, backend=True):
    cmd = ["/usr/bin/python3", os.path.join(ROOT, "scripts", "study.py"), "--out", out,
           "--work", work, "--train", os.path.join(BIN, "e2dc_train")] + SMALL + extra
    if backend:
        cmd += ["--backend", "slurm", "--wait"]
    else:
        cmd += ["--jobs", "2"]
    return sh(cmd, env, log=log)


def tables(report_path):
    with open(report_path) as f:
        text = f.read()
    return text[text.index("## Final returns per task"):]


def curve(path):
    """The evaluations of a run's CSV without the wall time: {steps: row}, the last row of a
    step winning (a resumed run may repeat one)."""
    rows = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            rows[int(r["steps"])] = tuple(v for k, v in sorted(r.items()) if k != "wall_s")
    return rows


def case_same_report(env, tmp, log):
    slurm = study(env, os.path.join(tmp, "out_slurm"), os.path.join(tmp, "work_slurm"),
                  ["--variants", "sac,e2dc", "--seeds", "0,1"], log)
    if slurm.returncode != 0:
        return "study.py --backend slurm failed (exit %d): %s" % (slurm.returncode,
                                                                 slurm.stdout[-1500:])
    if "submitted job array" not in slurm.stdout:
        return "nothing was submitted: " + slurm.stdout[-800:]
    local = study(env, os.path.join(tmp, "out_local"), os.path.join(tmp, "work_local"),
                  ["--variants", "sac,e2dc", "--seeds", "0,1"], log, backend=False)
    if local.returncode != 0:
        return "the local runner failed (exit %d): %s" % (local.returncode, local.stdout[-1500:])
    a = tables(os.path.join(tmp, "out_slurm", "report.md"))
    b = tables(os.path.join(tmp, "out_local", "report.md"))
    if a != b:
        return "the reports differ:\n--- slurm\n%s\n--- local\n%s" % (a[:3000], b[:3000])
    again = study(env, os.path.join(tmp, "out_slurm"), os.path.join(tmp, "work_slurm"),
                  ["--variants", "sac,e2dc", "--seeds", "0,1"], log)
    if "submitted" in again.stdout or again.returncode != 0:
        return "finished runs were submitted again: " + again.stdout[-800:]
    return None


def case_requeue(env, tmp, log):
    work = os.path.join(tmp, "work_requeue")
    out = os.path.join(tmp, "out_requeue")
    extra = ["--variants", "e2dc", "--seeds", "3", "--steps", "3000",
             "--set", "eval_every=500,checkpoint_every_updates=100000"]
    cmd = ["/usr/bin/python3", os.path.join(ROOT, "scripts", "study.py"), "--out", out, "--work",
           work, "--train", os.path.join(BIN, "e2dc_train")] + SMALL + extra + [
        "--backend", "slurm"]
    p = sh(cmd, env, log=log)
    if p.returncode != 0 or "submitted job array" not in p.stdout:
        return "submission failed: " + p.stdout[-1000:] + p.stderr[-500:]
    run_log = os.path.join(work, "runs", "cartpole", "e2dc", "seed3.log")
    csv_path = os.path.join(work, "runs", "cartpole", "e2dc", "seed3.csv")
    deadline = time.time() + 300
    while time.time() < deadline:
        if os.path.exists(csv_path) and os.path.getsize(csv_path) > 0:
            with open(csv_path) as f:
                if len(f.read().splitlines()) >= 3:  # the header and two evaluations
                    break
        time.sleep(0.2)
    else:
        return "the run did not evaluate twice in 300 s: " + open(run_log).read()[-800:]
    job = "%s_0" % p.stdout.split("submitted job array ")[1].split(":")[0]
    sig = sh(["scancel", "--batch", "--signal=TERM", job], env, log=log)
    if sig.returncode != 0:
        return "scancel --signal failed: " + sig.stderr
    # Released from SLURM's requeue delay as soon as it is pending again.
    released = False
    while time.time() < deadline + 300:
        q = sh(["squeue", "-h", "-r", "-o", "%i|%T", "-j", job.split("_")[0]], env)
        state = dict(l.split("|") for l in q.stdout.split()).get(job) if q.returncode == 0 else None
        if state == "PENDING" and not released:
            sh(["scontrol", "update", "jobid=" + job, "starttime=now"], env, log=log)
            released = True
        if state is None and released:
            break
        time.sleep(0.5)
    with open(run_log) as f:
        text = f.read()
    if "stopped by signal 15" not in text or "--resume true" not in text:
        return "the run was not stopped and resumed: " + text[-1500:]
    info = sh(["scontrol", "show", "job", "-o", job], env).stdout
    if "Restarts=1" not in info or "JobState=COMPLETED" not in info:
        return "SLURM did not requeue and complete the element once: " + info[:600]
    plain = os.path.join(tmp, "plain.csv")
    q = sh([os.path.join(BIN, "e2dc_train"), "--config",
            os.path.join(ROOT, "config", "variants", "e2dc.yaml"), "--config",
            os.path.join(ROOT, "config", "tasks", "cartpole.yaml")] + train_flags(extra) +
           ["--csv", plain], env, log=log)
    if q.returncode != 0:
        return "the uninterrupted run failed: " + q.stdout[-500:] + q.stderr[-500:]
    a, b = curve(csv_path), curve(plain)
    if a != b:
        return "the requeued run's CSV differs from an uninterrupted run's:\n%s\n%s" % (a, b)
    return None


def train_flags(extra):
    """SMALL + extra as the e2dc_train flags study.py gives an e2dc run (no csv, checkpoint)."""
    args = SMALL + extra
    flags = []
    i = 0
    while i < len(args):
        k = args[i]
        if k in ("--set", "--set-for"):
            kvs = args[i + 1]
            if k == "--set-for":
                names, kvs = kvs.split(":", 1)
                if "e2dc" not in names.split("+"):
                    i += 2
                    continue
            for kv in kvs.split(","):
                key, value = kv.split("=", 1)
                flags += ["--" + key, value]
            i += 2
        elif k == "--steps":
            flags += ["--steps", args[i + 1]]
            i += 2
        elif k == "--seeds":
            flags += ["--seed", args[i + 1]]
            i += 2
        else:
            i += 2 if k in ("--tasks", "--variants", "--bootstrap-reps") else 1
    return flags + ["--log_every", "0"]


def case_failing_element(env, tmp, log):
    work = os.path.join(tmp, "work_fail")
    p = study(env, os.path.join(tmp, "out_fail"), work,
              ["--variants", "sac", "--seeds", "0",
               "--extra", "broken:sac:cartpole:task_library=/nonexistent/libtasks.so"], log)
    if p.returncode == 0:
        return "a study with a failing run exited 0: " + p.stdout[-800:]
    lines = [l for l in p.stdout.splitlines() if l.startswith("study status: ")]
    good = [l for l in lines if "cartpole sac seed 0: done" in l]
    bad = [l for l in lines if "cartpole sac-broken seed 0: failed (exit 2; log " in l]
    if not good or not bad:
        return "status does not say done and failed with its log:\n" + "\n".join(lines)
    failed_log = bad[0].split("log ")[1].split(")")[0]
    with open(failed_log) as f:
        if "nonexistent" not in f.read():
            return "the failed run's log does not name the missing library: " + failed_log
    return None


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", ".ws", "build",
                                                             "test_results", "e2dc")
    logdir = os.path.join(out, "slurm_study")
    shutil.rmtree(logdir, ignore_errors=True)
    os.makedirs(logdir)
    suite = ET.Element("testsuite", name="slurm_study")
    tmp = tempfile.mkdtemp(prefix="e2dc_slurm_")
    cluster = os.path.join(tmp, "cluster")
    env = dict(os.environ, SLURM_CONF=os.path.join(cluster, "slurm.conf"))
    log = os.path.join(logdir, "commands.log")
    cases = (("same_report", case_same_report), ("requeue", case_requeue),
             ("failing_element", case_failing_element))
    failed = 0
    t_all = time.time()
    try:
        up = sh(["bash", os.path.join(ROOT, "scripts", "slurm_local.sh"), "start", cluster, "2"],
                env, timeout=120, log=log)
        for name, case in cases:
            t0 = time.time()
            if up.returncode != 0:
                why = "the local SLURM did not start: " + up.stderr[-1500:]
            else:
                try:
                    why = case(env, tmp, log)
                except Exception as exc:  # a broken backend or test is a failure, named
                    why = "%s: %s" % (type(exc).__name__, exc)
            seconds = time.time() - t0
            tc = ET.SubElement(suite, "testcase", classname="slurm_study", name=name,
                               time="%.1f" % seconds)
            if why:
                failed += 1
                ET.SubElement(tc, "failure", message=why.splitlines()[0][:300]).text = why
            print("slurm_study_test: %s %s (%.0f s)" % (
                name, "FAILED: " + why[:2000] if why else "passed", seconds), flush=True)
    finally:
        for f in glob.glob(os.path.join(cluster, "*.log")):
            shutil.copy(f, logdir)
        sh(["bash", os.path.join(ROOT, "scripts", "slurm_local.sh"), "stop", cluster], env,
           timeout=60, log=log)
        shutil.rmtree(tmp, ignore_errors=True)
    suite.set("tests", str(len(cases)))
    suite.set("failures", str(failed))
    ET.ElementTree(suite).write(os.path.join(out, "slurm_study.xml"), encoding="utf-8",
                                xml_declaration=True)
    print("slurm_study_test: %.0f s in all" % (time.time() - t_all), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
