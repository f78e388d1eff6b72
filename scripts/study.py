#!/usr/bin/python3
"""Learning study: variants x seeds x tasks with e2dc_train, then curves, tables with interval
estimates and distribution-matching figures.

Runs live in a work folder (--work, default .study/ in the source tree, ignored by git):
WORK/runs/TASK/VARIANT[-TAG]/seedS.{csv,ckpt,log,started,done}. Only the report goes to --out.
Each run is one e2dc_train process with the variant's and the task's YAML files, the protocol's
overrides and its own seed. Its markers (seedS.started when it starts, seedS.done when it has
finished) record the commit and build the binary was made from (e2dc_train --build-info) and every
resolved setting (e2dc_train ... --print-settings). A finished run whose marker matches is skipped;
one that does not (another commit, build or setting) is redone from scratch, or kept and flagged in
the report with --keep-stale. A cut-off run resumes from its checkpoint (bit for bit) when its
start marker matches, else starts again. As many runs go at once as --jobs (default: the cores).

  study.py --out docs/study --tasks hopper,halfcheetah --variants sac,iqn,e2dc --seeds 0,1 \
           --steps 50000 [--set key=value ...] [--extra TAG:VARIANT:TASK:key=value,...]
           [--work DIR] [--source DIR] [--report-only] [--keep-stale] [--order seed]
           [--commit-runs]
"""
import argparse
import hashlib
import json
import os
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_report  # noqa: E402
import study_slurm  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def find_binary(name, given=None):
    candidates = [given] if given else []
    candidates += [os.path.join(ROOT, "build", ".ws", "devel", "lib", "e2dc", name)]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


# Settings that name a run's own files or how it is started, not what it computes.
NOT_FINGERPRINTED = ("csv", "checkpoint", "resume", "overwrite", "log_every")


class Run:
    def __init__(self, work, source, preset, task, variant, seed, tag, settings):
        self.task, self.variant, self.seed, self.tag = task, variant, seed, tag
        self.work = work
        self.source, self.preset = source, preset
        self.settings = settings  # ordered (key, value): the protocol's, then the extra's
        self.label = variant + ("-" + tag if tag else "")
        self.dir = os.path.join(work, "runs", task, self.label)
        base = os.path.join(self.dir, "seed%d" % seed)
        self.csv, self.ckpt, self.log, self.started, self.done, self.failed = (
            base + e for e in (".csv", ".ckpt", ".log", ".started", ".done", ".failed"))
        self.quantile_critic = variant != "sac"
        self.identity = None  # set by identify()
        self.state = "new"    # new | done | stale | resumable | failed | stopped
        self.key = "%s/%s/seed%d" % (task, self.label, seed)

    def base_command(self, train):
        cmd = [train, "--config", os.path.join(self.source, "config", "variants",
                                               self.variant + ".yaml"),
               "--config", os.path.join(self.source, "config", "tasks", self.task + ".yaml")]
        if self.preset:
            cmd += ["--config", self.preset]
        for k, v in self.settings:
            cmd += ["--" + k, v]
        return cmd + ["--seed", str(self.seed)]

    def command(self, train, resume):
        cmd = self.base_command(train) + ["--csv", self.csv, "--checkpoint", self.ckpt]
        if resume:
            cmd += ["--resume", "true"]
        return cmd

    def identify(self, train, build):
        """What this run computes: the binary's build and every resolved setting."""
        p = subprocess.run(self.base_command(train) + ["--print-settings"], capture_output=True,
                           text=True)
        if p.returncode != 0:
            self.identity = None
            return p.stderr.strip() or "e2dc_train --print-settings failed (exit %d)" % p.returncode
        settings = {}
        for line in p.stdout.splitlines():
            k, _, v = line.partition(": ")
            if k not in NOT_FINGERPRINTED:
                settings[k] = v
        ident = {"build": build, "settings": settings}
        ident["fingerprint"] = hashlib.sha256(
            json.dumps(ident, sort_keys=True).encode()).hexdigest()[:16]
        self.identity = ident
        return None

    def difference(self, marker_path):
        """None when the marker records this run's build and settings, else what differs."""
        try:
            with open(marker_path) as f:
                old = json.load(f)
        except (OSError, ValueError) as e:
            return "unreadable marker (%s)" % e
        why = []
        for part in ("build", "settings"):
            was, now = old.get(part) or {}, self.identity[part]
            for k in sorted(set(was) | set(now)):
                if was.get(k) != now.get(k):
                    why.append("%s %s -> %s" % (k, was.get(k), now.get(k)))
        return ", ".join(why) or None

    def marker(self, **more):
        m = dict(self.identity)
        m.update(more)
        return m


class CsvRun:
    """A finished run known only by its CSV (a report's runs/TASK/ARM/seedS.csv)."""

    def __init__(self, path, task, label, seed):
        self.task, self.label, self.seed = task, label, seed
        self.variant = label.split("-")[0]
        self.csv = path
        self.dir = os.path.dirname(path)
        self.ckpt = None
        self.quantile_critic = self.variant != "sac"
        self.state = "done"


def csv_runs(folder, tasks, variants):
    """Every FOLDER/TASK/ARM/seedS.csv as a finished run: tasks and arms in the given order
    first, then the others by name."""
    runs = []
    for task in sorted(os.listdir(folder)):
        for arm in sorted(os.listdir(os.path.join(folder, task))):
            for name in os.listdir(os.path.join(folder, task, arm)):
                if name.startswith("seed") and name.endswith(".csv"):
                    runs.append(CsvRun(os.path.join(folder, task, arm, name), task, arm,
                                       int(name[4:-4])))
    if not runs:
        sys.exit("study: --from-runs: no TASK/ARM/seedS.csv under %s" % folder)

    def rank(order, x):
        return (order.index(x), "") if x in order else (len(order), x)

    runs.sort(key=lambda r: (rank(tasks, r.task), rank(variants, r.label), r.seed))
    return runs


FIRST_HEADER = "The report these runs were first listed in began:"


def first_header(path):
    """The header of the report a recomputed one replaces (its provenance: the binary, the
    settings, the wall times), quoted; from a recomputed report, the header it kept."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return []
    head = text.split("\n## ", 1)[0].splitlines()
    if FIRST_HEADER in head:
        return head[head.index(FIRST_HEADER):]
    if not head or head[0] != "# Study report" or not text.startswith("# Study report\n\nGen"):
        return []
    body = head[1:]
    while body and not body[0].strip():
        body = body[1:]
    while body and not body[-1].strip():
        body = body[:-1]
    return [FIRST_HEADER, ""] + [("> " + l).rstrip() for l in body] + [""]


def from_runs_header(folder, runs, previous=()):
    commits = set()
    for r in runs:
        try:
            with open(r.csv[:-len(".csv")] + ".json") as f:
                commits.add(json.load(f)["build"]["commit"])
        except (OSError, ValueError, KeyError):
            commits.add(None)
    made = ("The runs' markers beside them name the binary's commit: %s." % ", ".join(
        "`%s`" % c for c in sorted(commits)) if None not in commits else
        "No marker beside every CSV names the binary that made the runs%s." % (
            " (the first report's header below does)" if previous else ""))
    lines = ["# Study report", "",
             "Recomputed by `scripts/study.py --from-runs %s` from the per-run CSVs there; the "
             "runs themselves were not repeated. %s" % (os.path.relpath(folder, ROOT), made), "",
             "| arm | task(s) | seeds |", "|---|---|---|"]
    for arm in dict.fromkeys(r.label for r in runs):
        mine = [r for r in runs if r.label == arm]
        lines.append("| %s | %s | %s |" % (arm, ", ".join(dict.fromkeys(r.task for r in mine)),
                                           ",".join(str(s) for s in sorted(set(
                                               r.seed for r in mine)))))
    return lines + [""] + list(previous)


def build_info(train):
    """e2dc_train --build-info as a dict (commit, build_type, compiler, flags, ...)."""
    p = subprocess.run([train, "--build-info"], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("study: %s --build-info failed: %s" % (train, p.stderr.strip()))
    info = {}
    for line in p.stdout.splitlines():
        k, _, v = line.partition(": ")
        info[k] = v
    return info


def write_json(path, obj):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(tmp, path)


def parse_pairs(items):
    out = []
    for item in items:
        for kv in item.split(","):
            if not kv:
                continue
            if "=" not in kv:
                sys.exit("study: expected key=value, got '%s'" % kv)
            k, v = kv.split("=", 1)
            out.append((k.strip(), v.strip()))
    return out


def classify(run, keep_stale):
    """Sets run.state from its markers; removes the files of a run that must start again."""
    if os.path.exists(run.done):
        why = run.difference(run.done)
        if why is None:
            run.state = "done"
            return None
        if keep_stale:
            run.state = "stale"
            return "kept stale (--keep-stale): " + why
        clear(run)
        run.state = "new"
        return "redo: " + why
    if os.path.exists(run.ckpt) and os.path.exists(run.started):
        why = run.difference(run.started)
        if why is None:
            run.state = "resumable"
            return None
        clear(run)
        return "restart: " + why
    if os.path.exists(run.ckpt) or os.path.exists(run.csv):
        clear(run)
        return "restart: no start marker"
    return None


def clear(run):
    for path in (run.csv, run.ckpt, run.log, run.started, run.done, run.failed):
        if os.path.exists(path):
            os.remove(path)
    for companion in (".weights", ".yaml", ".tmp"):
        if os.path.exists(run.ckpt + companion):
            os.remove(run.ckpt + companion)
    # The distribution matching's results of the old checkpoint (study_report.w1_for).
    prefix = "seed%d.w1_" % run.seed
    if os.path.isdir(run.dir):
        for name in os.listdir(run.dir):
            if name.startswith(prefix):
                os.remove(os.path.join(run.dir, name))


# e2dc_train's exit status after SIGTERM or SIGINT: it stopped with its checkpoint written.
STOPPED = 3
_children = set()
_children_lock = threading.Lock()


def forward_signal(sig, _frame=None):
    """Passes a stop signal on to the runs' e2dc_train processes: each saves its checkpoint and
    exits with STOPPED (a repeated SIGTERM changes nothing)."""
    with _children_lock:
        for proc in list(_children):
            try:
                proc.send_signal(sig)
            except OSError:
                pass


def execute(run, train, progress, on_done=None):
    if run.state in ("done", "stale"):
        progress("skip (%s)" % run.state, run)
        return True
    os.makedirs(run.dir, exist_ok=True)
    if os.path.exists(run.failed):
        os.remove(run.failed)
    resume = run.state == "resumable"
    cmd = run.command(train, resume)
    if not resume:
        write_json(run.started, run.marker(command=cmd))
    progress("start" + (" (resume)" if resume else ""), run)
    t0 = time.time()
    with open(run.log, "a") as log:
        log.write("# %s\n" % " ".join(cmd))
        log.flush()
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        with _children_lock:
            _children.add(proc)
        try:
            rc = proc.wait()
        finally:
            with _children_lock:
                _children.discard(proc)
    if rc == STOPPED:
        run.state = "stopped"
        progress("stopped by a signal with its checkpoint written (it resumes)", run)
        return False
    if rc != 0:
        run.state = "failed"
        write_json(run.failed, run.marker(command=cmd, exit_status=rc, log=run.log))
        progress("FAILED (exit %d, see %s)" % (rc, run.log), run)
        return False
    write_json(run.done, run.marker(command=cmd, wall_s=round(time.time() - t0, 1)))
    run.state = "done"
    progress("done in %.0f s" % (time.time() - t0), run)
    if on_done:
        on_done(run)
    return True


class RunCommitter:
    """Copies a finished run's CSV and done marker into the report's folder (OUT/runs/TASK/ARM/
    seedS.csv and seedS.json) and commits the two files to the git checkout that holds OUT, so
    that finished runs survive the loss of the work folder. Only those paths are committed;
    a commit that fails (another git command holds the index) is tried again, and the files
    of a run whose commit failed for good go in with the next one."""

    def __init__(self, out):
        self.out = out
        self.lock = threading.Lock()
        self.pending = []
        p = subprocess.run(["git", "-C", out, "rev-parse", "--show-toplevel"],
                           capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit("study: --commit-runs: %s is not in a git checkout" % out)
        self.top = p.stdout.strip()

    def __call__(self, run):
        dest = os.path.join(self.out, "runs", run.task, run.label)
        os.makedirs(dest, exist_ok=True)
        csv = os.path.join(dest, "seed%d.csv" % run.seed)
        marker = os.path.join(dest, "seed%d.json" % run.seed)
        with open(run.csv) as f, open(csv + ".tmp", "w") as g:
            g.write(f.read())
        os.replace(csv + ".tmp", csv)
        with open(run.done) as f:
            write_json(marker, json.load(f))
        with self.lock:
            self.pending += [os.path.relpath(csv, self.top), os.path.relpath(marker, self.top)]
            msg = "study: %s %s seed %d finished (built from %s)" % (
                run.task, run.label, run.seed, run.identity["build"].get("commit"))
            for attempt in range(10):
                add = subprocess.run(["git", "-C", self.top, "add", "--"] + self.pending,
                                     capture_output=True, text=True)
                commit = add.returncode == 0 and subprocess.run(
                    ["git", "-C", self.top, "commit", "-q", "-m", msg, "--"] + self.pending,
                    capture_output=True, text=True)
                if commit and commit.returncode == 0:
                    print("study: committed %s" % ", ".join(self.pending), flush=True)
                    self.pending = []
                    return
                time.sleep(3 * (attempt + 1))
            print("study: could not commit %s: %s" % (", ".join(self.pending), (
                commit.stderr if commit else add.stderr).strip()), flush=True)


def wall_times(runs):
    """Median wall time per arm of the finished runs (from their done markers), in s."""
    out = {}
    for r in runs:
        if r.state != "done":
            continue
        try:
            with open(r.done) as f:
                out.setdefault((r.task, r.label), []).append(float(json.load(f)["wall_s"]))
        except (OSError, ValueError, KeyError):
            continue
    return out


def header(runs, build, args):
    lines = ["# Study report", "",
             "Generated by `scripts/study.py` (protocol: `scripts/run_study.sh`, `make study`). "
             "Binary built from commit `%s` (%s, %s, flags `%s`, oneDNN %s)." % (
                 build.get("commit"), build.get("build_type"), build.get("compiler"),
                 build.get("flags", "").strip(), build.get("onednn")), "",
             "| arm | task(s) | seeds | settings after the variant's and task's files%s | "
             "median wall s per run |" % (" and `%s`" % os.path.relpath(args.preset, ROOT)
                                          if args.preset else ""),
             "|---|---|---|---|---|"]
    walls = wall_times(runs)
    arms = list(dict.fromkeys(r.label for r in runs))
    for arm in arms:
        mine = [r for r in runs if r.label == arm]
        tasks = list(dict.fromkeys(r.task for r in mine))
        seeds = sorted(set(r.seed for r in mine))
        sets = " ".join("%s=%s" % kv for kv in mine[0].settings if kv[0] != "log_every")
        w = [x for t in tasks for x in walls.get((t, arm), [])]
        lines.append("| %s | %s | %s | `%s` | %s |" % (
            arm, ", ".join(tasks), ",".join(map(str, seeds)), sets,
            "%.0f" % sorted(w)[len(w) // 2] if w else "-"))
    if args.backend == "slurm":
        where = "each run an element of a SLURM job array (the batch scripts are in WORK/slurm/)"
    else:
        where = "%s at a time on a %d-core machine" % (
            "one run" if args.jobs == 1 else "%d runs" % args.jobs, os.cpu_count() or 1)
    lines += ["", "Wall times: %s, while other work may have shared it; they are not "
              "benchmarks." % where, ""]
    return lines


def element_main(spec_path, index):
    """study.py --slurm-element SPEC INDEX: one element of a SLURM job array."""
    def make_run(spec):
        return Run(spec["work"], spec["source"], spec["preset"], spec["task"], spec["variant"],
                   spec["seed"], spec["tag"], [tuple(kv) for kv in spec["settings"]])
    return study_slurm.element(spec_path, index, make_run, classify, execute, forward_signal)


def run_slurm(args, runs, train, build, out, work, dist_match):
    """--backend slurm: submit what is neither done nor queued, and with --wait the report."""
    jobs = study_slurm.load_jobs(work)
    held = study_slurm.queue_states([j["job"].split("_")[0] for j in jobs.values()])
    for r in runs:
        if r.state == "failed":  # its settings do not resolve
            continue
        if jobs.get(r.key, {}).get("job") in held:
            r.state = "queued"  # its element owns its files now: leave them alone
        elif args.status:
            r.state = "done" if os.path.exists(r.done) and r.difference(r.done) is None else "new"
        else:
            note = classify(r, args.keep_stale)
            if note:
                print("study: %s %s seed %d: %s" % (r.task, r.label, r.seed, note), flush=True)
    if not args.status:
        def say(r, what):
            print("study: %s %s seed %d: %s" % (r.task, r.label, r.seed, what), flush=True)
        if not study_slurm.submit(runs, train, task_info_for(train), args, work,
                                  os.path.abspath(__file__), say):
            return 1
        if args.wait:
            last = [0.0]

            def tick(held_now):
                if time.time() - last[0] >= 60:
                    last[0] = time.time()
                    print("study: waiting for %d element(s) in SLURM's queue" % len(held_now),
                          flush=True)
            study_slurm.wait(runs, work, on_poll=tick)
    for r in runs:
        if r.state == "failed" and not os.path.exists(r.started):
            continue
        done = os.path.exists(r.done)
        r.state = "done" if done and r.difference(r.done) is None else (
            "stale" if done and args.keep_stale else r.state if not args.wait else "missing")
    lines, summary = study_slurm.status(runs, work)
    for line in lines:
        print("study status: " + line, flush=True)
    print("study status: " + summary, flush=True)
    if args.status or not args.wait:
        return 0
    study_report.report(out, runs, report_options(args, work),
                        {"task_info": task_info_for(train), "dist_match": dist_match},
                        header(runs, build, args))
    return 0 if all(r.state in ("done", "stale") for r in runs) else 1


def task_info_for(train):
    return find_binary("e2dc_task_info", os.path.join(os.path.dirname(train), "e2dc_task_info"))


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "--slurm-element":
        return element_main(sys.argv[2], int(sys.argv[3]))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="the report's folder (tables, figures, CSVs)")
    ap.add_argument("--work", default=os.path.join(ROOT, ".study"),
                    help="the runs' folder (checkpoints, logs, markers; default .study/)")
    ap.add_argument("--source", default=ROOT,
                    help="the source tree whose config/ the runs read (default this one)")
    ap.add_argument("--keep-stale", action="store_true",
                    help="keep finished runs whose commit, build or settings differ, flagged")
    ap.add_argument("--tasks", default="hopper,halfcheetah")
    ap.add_argument("--variants", default="sac,iqn,e2dc")
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--preset", default="",
                    help="a settings file loaded after the variant's and the task's")
    ap.add_argument("--steps", type=int, default=None, help="environment steps per run")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE[,...]",
                    help="e2dc_train settings for every run (after the YAML files)")
    ap.add_argument("--set-for", action="append", default=[], metavar="V1+V2:KEY=VALUE[,...]",
                    help="settings for the named variants only (e.g. iqn+e2dc:num_quantiles=16)")
    ap.add_argument("--extra", action="append", default=[], metavar="TAG:VARIANT:TASK:K=V,...",
                    help="an additional arm: VARIANT on TASK with these settings, labelled "
                         "VARIANT-TAG, or VARIANT when TAG is empty "
                         "(e.g. sampled:e2dc:hopper:ucb_fractions=sampled, :iqn_mtv:hopper:)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--order", choices=("arm", "seed"), default="arm",
                    help="within a task: every seed of an arm in turn (arm), or every arm of a "
                         "seed in turn (seed: a cut-off study has whole seeds)")
    ap.add_argument("--backend", choices=("local", "slurm"), default="local",
                    help="local: --jobs runs at once on this machine; slurm: one job array per "
                         "resource shape, one element per run (sbatch)")
    ap.add_argument("--partition", default="", help="slurm: the partition")
    ap.add_argument("--account", default="", help="slurm: the account")
    ap.add_argument("--time", default="", help="slurm: each element's time limit (e.g. 04:00:00); "
                    "the element is signalled --signal-lead s before it, checkpoints and is "
                    "requeued")
    ap.add_argument("--signal-lead", type=int, default=study_slurm.SIGNAL_LEAD_S,
                    help="slurm: seconds between the stop signal and the time limit")
    ap.add_argument("--sbatch-arg", action="append", default=[], metavar="OPTION",
                    help="slurm: an sbatch option for every array (e.g. --qos=long)")
    ap.add_argument("--slurm-job-name", default="e2dc-study")
    ap.add_argument("--wait", action="store_true",
                    help="slurm: wait until SLURM has run every element, then report")
    ap.add_argument("--status", action="store_true",
                    help="slurm: what is pending, running, done and failed; nothing is submitted")
    ap.add_argument("--commit-runs", action="store_true",
                    help="commit each finished run's CSV and marker (OUT/runs/...) to the git "
                         "checkout that holds OUT")
    ap.add_argument("--train", default=None, help="path of e2dc_train")
    ap.add_argument("--dist-match", default=None, help="path of e2dc_dist_match")
    ap.add_argument("--rollouts", type=int, default=100,
                    help="Monte-Carlo rollouts per start state of the distribution matching")
    ap.add_argument("--w1-starts", type=int, default=1,
                    help="start states per final checkpoint for the distribution matching")
    ap.add_argument("--report-only", action="store_true")
    ap.add_argument("--from-runs", default="", metavar="DIR",
                    help="only the report, from the per-run CSVs DIR/TASK/ARM/seedS.csv (a "
                         "report's runs/ folder), with DIR/../random_returns.csv and "
                         "DIR/../w1.csv when present; nothing is run and no binary is needed")
    ap.add_argument("--no-dist-match", action="store_true")
    ap.add_argument("--compare", action="append", default=[], metavar="X:Y,...",
                    help="arm pairs for the probability of improvement P(X > Y)")
    ap.add_argument("--reference", default="", metavar="TASK=RETURN,...",
                    help="the return that normalises to 1 per task (0 is a random policy)")
    ap.add_argument("--reference-name", default="the reference")
    ap.add_argument("--w1-task", default="", help="the task whose final checkpoints get the "
                    "distribution matching (every quantile-critic arm on it)")
    ap.add_argument("--panel-reference", default="",
                    help="arms drawn beside a task's own extra arms in its second panel")
    ap.add_argument("--bootstrap-reps", type=int, default=study_report.st.DEFAULT_REPS,
                    help="random resamples of an interval whose distinct resamples are too many "
                         "to enumerate")
    args = ap.parse_args()

    if args.from_runs:
        return report_from_runs(args)
    train = find_binary("e2dc_train", args.train)
    if not train:
        sys.exit("study: e2dc_train not found (make build, or --train PATH)")
    dist_match = None if args.no_dist_match else find_binary("e2dc_dist_match", args.dist_match)
    out = os.path.abspath(args.out)
    work = os.path.abspath(args.work)
    source = os.path.abspath(args.source)
    preset = os.path.abspath(args.preset) if args.preset else ""
    os.makedirs(out, exist_ok=True)
    os.makedirs(work, exist_ok=True)
    build = build_info(train)

    common = parse_pairs(args.set)
    if args.steps is not None:
        common.append(("steps", str(args.steps)))
    common.append(("log_every", "0"))
    per_variant = {}
    for item in args.set_for:
        if ":" not in item:
            sys.exit("study: --set-for wants V1+V2:KEY=VALUE,..., got '%s'" % item)
        names, kvs = item.split(":", 1)
        for v in names.split("+"):
            per_variant.setdefault(v, []).extend(parse_pairs([kvs]))

    def settings(variant, more=()):
        return common + per_variant.get(variant, []) + list(more)

    seeds = [int(s) for s in args.seeds.split(",") if s]
    runs = []
    for task in [t for t in args.tasks.split(",") if t]:
        for variant in [v for v in args.variants.split(",") if v]:
            for seed in seeds:
                runs.append(Run(work, source, preset, task, variant, seed, "", settings(variant)))
    for extra in args.extra:
        try:
            tag, variant, task, kvs = extra.split(":", 3)
        except ValueError:
            sys.exit("study: --extra wants TAG:VARIANT:TASK:K=V,..., got '%s'" % extra)
        for seed in seeds:
            runs.append(Run(work, source, preset, task, variant, seed, tag,
                            settings(variant, parse_pairs([kvs]))))

    # Task by task (an extra arm beside its task), so that a cut-off study has whole tasks.
    order = list(dict.fromkeys([t for t in args.tasks.split(",") if t] + [r.task for r in runs]))
    if args.order == "seed":
        labels = list(dict.fromkeys(r.label for r in runs))
        runs.sort(key=lambda r: (order.index(r.task), r.seed, labels.index(r.label)))
    else:
        runs.sort(key=lambda r: order.index(r.task))

    lock = threading.Lock()
    finished = [0]

    def progress(what, run):
        with lock:
            if what.startswith("done") or what.startswith("skip") or "FAILED" in what:
                finished[0] += 1
            print("study [%d/%d] %s %s seed %d: %s" % (finished[0], len(runs), run.task, run.label,
                                                       run.seed, what), flush=True)

    print("study: %s, commit %s" % (train, build.get("commit")), flush=True)
    ok = True
    for r in runs:
        why = r.identify(train, build)
        if why:
            r.state = "failed"
            progress("FAILED (settings: %s)" % why, r)
            ok = False
    if args.backend == "slurm" and not args.report_only:
        return max(run_slurm(args, runs, train, build, out, work, dist_match), 0 if ok else 1)
    for r in runs:
        if r.state == "failed":
            continue
        if args.report_only:
            r.state = "done" if (os.path.exists(r.done) and r.difference(r.done) is None) else (
                "stale" if os.path.exists(r.done) else "missing")
            continue
        note = classify(r, args.keep_stale)
        if note:
            print("study: %s %s seed %d: %s" % (r.task, r.label, r.seed, note), flush=True)
    if not args.report_only:
        on_done = RunCommitter(out) if args.commit_runs else None
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            ok = all(list(pool.map(lambda r: execute(r, train, progress, on_done),
                                   [r for r in runs if r.state != "failed"]))) and ok
    task_info = task_info_for(train)
    opts = report_options(args, work)
    study_report.report(out, runs, opts, {"task_info": task_info, "dist_match": dist_match},
                        header(runs, build, args))
    return 0 if ok else 1


def report_options(args, work):
    return {"reps": args.bootstrap_reps, "work": work, "w1_task": args.w1_task,
            "w1_starts": args.w1_starts, "rollouts": args.rollouts,
            "compare": [tuple(p.split(":", 1)) for p in ",".join(args.compare).split(",") if p],
            "reference": {k: float(v) for k, v in parse_pairs([args.reference])},
            "reference_name": args.reference_name,
            "reference_short": args.reference_name.split(",")[0],
            "panel_reference": [a for a in args.panel_reference.split(",") if a]}


def report_from_runs(args):
    folder = os.path.abspath(args.from_runs)
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    runs = csv_runs(folder, [t for t in args.tasks.split(",") if t],
                    [v for v in args.variants.split(",") if v])
    opts = report_options(args, os.path.abspath(args.work))
    parent = os.path.dirname(folder)
    for key, name in (("random_csv", "random_returns.csv"), ("w1_csv", "w1.csv")):
        if os.path.exists(os.path.join(parent, name)):
            opts[key] = os.path.join(parent, name)
    previous = first_header(os.path.join(out, "report.md"))
    study_report.report(out, runs, opts, {"task_info": None, "dist_match": None},
                        from_runs_header(folder, runs, previous))
    return 0


if __name__ == "__main__":
    sys.exit(main())
