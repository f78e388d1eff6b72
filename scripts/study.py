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
import csv
import hashlib
import json
import math
import os
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def find_binary(name, given=None):
    candidates = [given] if given else []
    candidates += [os.path.join(ROOT, ".ws", "devel", "lib", "e2dc", name)]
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
        """None when the marker records this run's identity, else why not."""
        try:
            with open(marker_path) as f:
                old = json.load(f)
        except (OSError, ValueError) as e:
            return "unreadable marker (%s)" % e
        if old.get("fingerprint") == self.identity["fingerprint"]:
            return None
        why = []
        ob, nb = old.get("build", {}), self.identity["build"]
        for k in sorted(set(ob) | set(nb)):
            if ob.get(k) != nb.get(k):
                why.append("%s %s -> %s" % (k, ob.get(k), nb.get(k)))
        os_, ns = old.get("settings", {}), self.identity["settings"]
        for k in sorted(set(os_) | set(ns)):
            if os_.get(k) != ns.get(k):
                why.append("%s %s -> %s" % (k, os_.get(k), ns.get(k)))
        return ", ".join(why) or "fingerprint differs"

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


def read_curve(path):
    """steps -> (eval mean, wall_s); a resumed run may repeat a row: the last one wins."""
    rows = {}
    if not os.path.exists(path):
        return rows
    with open(path) as f:
        for r in csv.DictReader(f):
            try:
                rows[int(r["steps"])] = (float(r["eval_mean"]), float(r.get("wall_s") or "nan"))
            except (KeyError, ValueError):
                continue
    return dict(sorted(rows.items()))


def mean_std(xs):
    m = sum(xs) / len(xs)
    return m, math.sqrt(sum((x - m) ** 2 for x in xs) / len(xs))


def report(out, runs, args, dist_match):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [r for r in runs if r.state in ("done", "stale")]
    tasks = list(dict.fromkeys(r.task for r in runs))
    labels = list(dict.fromkeys(r.label for r in runs))
    lines = ["# Study results", "",
             "Protocol: `%s`" % " ".join(sys.argv[1:]) if not args.protocol_note else
             args.protocol_note, ""]
    table = {}
    for task in tasks:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for label in labels:
            curves = [read_curve(r.csv) for r in runs if r.task == task and r.label == label]
            curves = [c for c in curves if c]
            if not curves:
                continue
            common = sorted(set.intersection(*(set(c) for c in curves)))
            if not common:
                continue
            ms = [mean_std([c[s][0] for c in curves]) for s in common]
            m = [x[0] for x in ms]
            sd = [x[1] for x in ms]
            ax.plot(common, m, label="%s (%d seeds)" % (label, len(curves)))
            ax.fill_between(common, [a - b for a, b in zip(m, sd)], [a + b for a, b in zip(m, sd)],
                            alpha=0.2)
            last = common[-1]
            finals = [c[last][0] for c in curves]
            # A single evaluation is noisy: also the mean of each seed's last five.
            tail = common[-5:]
            recent = [sum(c[s][0] for s in tail) / len(tail) for c in curves]
            table[(task, label)] = (last, mean_std(finals), len(curves), mean_std(recent),
                                    tail[0])
        ax.set_title(task)
        ax.set_xlabel("environment steps")
        ax.set_ylabel("evaluation return (deterministic, mean of episodes)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "curves_%s.png" % task), dpi=110)
        plt.close(fig)

    for title, pick in (("Final evaluation", lambda v: (v[1], "%g K steps, %d seeds" %
                                                           (v[0] / 1000, v[2]))),
                        ("Mean of the last five evaluations",
                         lambda v: (v[3], "%g-%g K steps" % (v[4] / 1000, v[0] / 1000)))):
        lines += ["### " + title, "", "| task | " + " | ".join(labels) + " |",
                  "|---|" + "---|" * len(labels)]
        for task in tasks:
            cells = []
            for label in labels:
                if (task, label) in table:
                    (m, sd), what = pick(table[(task, label)])
                    cells.append("%.1f +- %.1f (%s)" % (m, sd, what))
                else:
                    cells.append("-")
            lines.append("| %s | %s |" % (task, " | ".join(cells)))
        lines.append("")
    lines.append("Returns of the deterministic policy (mean over the evaluation's episodes), mean "
                 "+- population std over seeds, at the last step every seed of the arm reached.")
    lines.append("")

    if dist_match:
        lines += ["## Distribution matching (final checkpoints)", "",
                  "| task | run | W1 | rollouts mean | rollouts std | critic mean | critic std |",
                  "|---|---|---|---|---|---|---|"]
        for r in runs:
            if not os.path.exists(r.done) or not os.path.exists(r.ckpt):
                continue
            name = "w1_%s_%s_seed%d" % (r.task, r.label, r.seed)
            res = os.path.join(out, name + ".txt")
            if not os.path.exists(res):
                cmd = [dist_match] + r.base_command(dist_match)[1:]
                cmd += ["--checkpoint", r.ckpt,
                        "--rollouts", str(args.rollouts),
                        "--csv", os.path.join(out, name + ".csv"),
                        "--png", os.path.join(out, name + ".png")]
                p = subprocess.run(cmd, capture_output=True, text=True)
                if p.returncode != 0:
                    print("study: %s failed: %s" % (name, p.stderr.strip()[-400:]))
                    continue
                with open(res, "w") as f:
                    f.write(p.stdout)
            with open(res) as f:
                final = [l for l in f.read().splitlines() if l.startswith("W1 ")]
            if not final:
                continue
            nums = parse_w1(final[-1])
            if nums:
                lines.append("| %s | %s seed %d | %.1f | %.1f | %.1f | %.1f | %.1f |" %
                             ((r.task, r.label, r.seed) + nums))
        lines.append("")
    with open(os.path.join(out, "results.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


def parse_w1(line):
    """'W1 12.3 | rollouts mean 95.1 std 3.2 (R 500) | critic mean 90.0 std 4.1 (N 64)'"""
    try:
        parts = [p.strip() for p in line.split("|")]
        w1 = float(parts[0].split()[1])
        r = parts[1].split()
        c = parts[2].split()
        return (w1, float(r[2]), float(r[4]), float(c[2]), float(c[4]))
    except (IndexError, ValueError):
        return None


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
    ap.add_argument("--protocol-note", default="", help="the protocol line of results.md")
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
    report(out, runs, args, dist_match)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
