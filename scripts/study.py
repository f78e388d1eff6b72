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
           [--work DIR] [--source DIR] [--report-only] [--keep-stale]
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
        self.source, self.preset = source, preset
        self.settings = settings  # ordered (key, value): the protocol's, then the extra's
        self.label = variant + ("-" + tag if tag else "")
        self.dir = os.path.join(work, "runs", task, self.label)
        base = os.path.join(self.dir, "seed%d" % seed)
        self.csv, self.ckpt, self.log, self.started, self.done = (
            base + e for e in (".csv", ".ckpt", ".log", ".started", ".done"))
        self.quantile_critic = variant != "sac"
        self.identity = None  # set by identify()
        self.state = "new"    # new | done | stale | resumable | failed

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
    for path in (run.csv, run.ckpt, run.log, run.started, run.done):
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


def execute(run, train, progress):
    if run.state in ("done", "stale"):
        progress("skip (%s)" % run.state, run)
        return True
    os.makedirs(run.dir, exist_ok=True)
    resume = run.state == "resumable"
    cmd = run.command(train, resume)
    if not resume:
        write_json(run.started, run.marker(command=cmd))
    progress("start" + (" (resume)" if resume else ""), run)
    t0 = time.time()
    with open(run.log, "a") as log:
        log.write("# %s\n" % " ".join(cmd))
        log.flush()
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    if rc != 0:
        run.state = "failed"
        progress("FAILED (exit %d, see %s)" % (rc, run.log), run)
        return False
    write_json(run.done, run.marker(command=cmd, wall_s=round(time.time() - t0, 1)))
    run.state = "done"
    progress("done in %.0f s" % (time.time() - t0), run)
    return True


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
    lines += ["", "Wall times: two runs at a time on the 2-core machine, one thread each, while "
              "other work shared it; they are not benchmarks.", ""]
    return lines


def main():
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
    ap.add_argument("--train", default=None, help="path of e2dc_train")
    ap.add_argument("--dist-match", default=None, help="path of e2dc_dist_match")
    ap.add_argument("--rollouts", type=int, default=100,
                    help="Monte-Carlo rollouts per start state of the distribution matching")
    ap.add_argument("--w1-starts", type=int, default=1,
                    help="start states per final checkpoint for the distribution matching")
    ap.add_argument("--report-only", action="store_true")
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
    ap.add_argument("--bootstrap-reps", type=int, default=2000)
    args = ap.parse_args()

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
            continue
        if args.report_only:
            r.state = "done" if (os.path.exists(r.done) and r.difference(r.done) is None) else (
                "stale" if os.path.exists(r.done) else "missing")
            continue
        note = classify(r, args.keep_stale)
        if note:
            print("study: %s %s seed %d: %s" % (r.task, r.label, r.seed, note), flush=True)
    if not args.report_only:
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            ok = all(list(pool.map(lambda r: execute(r, train, progress),
                                   [r for r in runs if r.state != "failed"]))) and ok
    task_info = find_binary("e2dc_task_info", os.path.join(os.path.dirname(train),
                                                           "e2dc_task_info"))
    opts = {"reps": args.bootstrap_reps, "work": work, "w1_task": args.w1_task,
            "w1_starts": args.w1_starts, "rollouts": args.rollouts,
            "compare": [tuple(p.split(":", 1)) for p in ",".join(args.compare).split(",") if p],
            "reference": {k: float(v) for k, v in parse_pairs([args.reference])},
            "reference_name": args.reference_name,
            "reference_short": args.reference_name.split(",")[0],
            "panel_reference": [a for a in args.panel_reference.split(",") if a]}
    study_report.report(out, runs, opts, {"task_info": task_info, "dist_match": dist_match},
                        header(runs, build, args))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
