"""The study's report (scripts/study.py calls report()): per-task interval estimates of the final
returns, normalised aggregates across tasks, probabilities of improvement, performance profiles,
IQM learning curves with bands, and distribution matching over several start states.

Everything it writes goes to OUT: report.md, curves_TASK.png, profile.png, the per-run CSVs
(runs/TASK/ARM/seedS.csv), random_returns.csv and w1.csv.
"""
import csv
import os
import re
import shutil
import subprocess

import numpy as np

import study_stats as st

INTERVALS = ("Intervals: 95%% percentile intervals of the stratified bootstrap, enumerated "
             "exactly (every distinct resample of the seeds with its probability; five seeds of "
             "one task have 126) when there are at most %d distinct resamples, else %d random "
             "resamples." % (st.EXACT_LIMIT, st.DEFAULT_REPS))


def read_curve(path):
    """steps -> eval mean; a resumed run may repeat a row: the last one wins."""
    rows = {}
    if not os.path.exists(path):
        return rows
    with open(path) as f:
        for r in csv.DictReader(f):
            try:
                rows[int(r["steps"])] = float(r["eval_mean"])
            except (KeyError, ValueError):
                continue
    return dict(sorted(rows.items()))


def fmt(point, lo, hi, digits=0):
    f = "%%.%df" % digits
    return (f + " [" + f + ", " + f + "]") % (point, lo, hi)


def random_returns(task_info, tasks, work, steps=50000):
    """The uniform-random policy's mean episode return per task (e2dc_task_info --rollout),
    cached in WORK/random_TASK.txt."""
    out = {}
    for task in tasks:
        cache = os.path.join(work, "random_%s_%d.txt" % (task, steps))
        if not os.path.exists(cache):
            p = subprocess.run([task_info, "--task", task, "--rollout", str(steps), "--seed", "0"],
                               capture_output=True, text=True)
            if p.returncode != 0:
                raise RuntimeError("e2dc_task_info --task %s: %s" % (task, p.stderr.strip()))
            with open(cache, "w") as f:
                f.write(p.stdout)
        with open(cache) as f:
            text = f.read()
        m = re.search(r"return mean (\S+)", text)
        n = re.search(r"\((\d+) more\)", text)
        if not m:
            raise RuntimeError("no 'return mean' in %s" % cache)
        out[task] = (float(m.group(1)), text)
    return out


def curve_band(curves, reps, seed):
    """Per evaluation step common to every run: IQM over runs with a bootstrap interval."""
    common = sorted(set.intersection(*(set(c) for c in curves)))
    pts, los, his = [], [], []
    for s in common:
        p, lo, hi = st.bootstrap_interval(lambda d: st.iqm(d["x"]),
                                          {"x": [c[s] for c in curves]}, reps=reps, seed=seed)
        pts.append(p)
        los.append(lo)
        his.append(hi)
    return common, pts, los, his


def w1_for(run, dist_match, starts, rollouts, work):
    """W1, rollout mean and critic mean per start state (cached beside the run)."""
    rows = []
    for start in range(starts):
        cache = os.path.join(run.dir, "seed%d.w1_start%d_r%d.txt" % (run.seed, start, rollouts))
        if not os.path.exists(cache):
            cmd = [dist_match] + run.base_command(dist_match)[1:]
            cmd += ["--checkpoint", run.ckpt, "--start_seed", str(start),
                    "--rollouts", str(rollouts), "--rollout_threads", "1"]
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode != 0:
                raise RuntimeError("%s: %s" % (" ".join(cmd), p.stderr.strip()[-400:]))
            with open(cache + ".tmp", "w") as f:
                f.write(p.stdout)
            os.replace(cache + ".tmp", cache)
        with open(cache) as f:
            last = [l for l in f.read().splitlines() if l.startswith("W1 ")]
        m = re.match(r"W1 (\S+) \| rollouts mean (\S+) std (\S+) \(R \d+\) \| "
                     r"critic mean (\S+) std (\S+)", last[-1] if last else "")
        if not m:
            raise RuntimeError("no W1 line in %s" % cache)
        rows.append([float(g) for g in m.groups()])
    return np.array(rows)  # columns: w1, rollout mean, rollout std, critic mean, critic std


def read_random_returns(path, tasks):
    """random_returns.csv of a report: {task: (random return, text)} for the given tasks."""
    with open(path) as f:
        rows = {r["task"]: float(r["random_return"]) for r in csv.DictReader(f)}
    missing = [t for t in tasks if t not in rows]
    if missing:
        raise RuntimeError("%s has no random return of %s" % (path, ", ".join(missing)))
    return {t: (rows[t], "") for t in tasks}


def read_w1(path, task):
    """w1.csv of a report: {(arm, seed): array of its start states' rows (w1, rollout mean,
    rollout std, critic mean, critic std)} of one task."""
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["task"] != task:
                continue
            out.setdefault((r["arm"], int(r["seed"])), []).append(
                [float(r[k]) for k in ("w1", "rollout_mean", "rollout_std", "critic_mean",
                                       "critic_std")])
    return {k: np.array(v) for k, v in out.items()}


def report(out, runs, opts, tools, header_lines):
    """opts: reps, compare [(a, b)], reference {task: value}, reference_name, w1_task,
    w1_starts, rollouts, work. tools: task_info, dist_match (may be None)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = list(dict.fromkeys(r.task for r in runs))
    arms = list(dict.fromkeys(r.label for r in runs))
    complete = [r for r in runs if r.state in ("done", "stale")]
    missing = [r for r in runs if r.state not in ("done", "stale")]
    stale = [r for r in runs if r.state == "stale"]
    lines = list(header_lines)
    if missing:
        lines += ["**Missing runs** (not finished, so not in any number below): " +
                  ", ".join("%s %s seed %d" % (r.task, r.label, r.seed) for r in missing), ""]
    if stale:
        lines += ["**Stale runs kept** (their marker names another commit, build or setting): " +
                  ", ".join("%s %s seed %d" % (r.task, r.label, r.seed) for r in stale), ""]

    curves, final, last5, by_seed = {}, {}, {}, {}
    for r in complete:
        c = read_curve(r.csv)
        if not c:
            continue
        dest = os.path.join(out, "runs", r.task, r.label)
        os.makedirs(dest, exist_ok=True)
        target = os.path.join(dest, "seed%d.csv" % r.seed)
        if not (os.path.exists(target) and os.path.samefile(r.csv, target)):
            shutil.copyfile(r.csv, target)
        curves.setdefault((r.task, r.label), []).append(c)
        steps = sorted(c)
        final.setdefault((r.task, r.label), []).append(c[steps[-1]])
        by_seed.setdefault((r.task, r.label), {})[r.seed] = c[steps[-1]]
        last5.setdefault((r.task, r.label), []).append(np.mean([c[s] for s in steps[-5:]]))

    reps = opts["reps"]
    # Per task.
    lines += ["## Final returns per task", "",
              "Deterministic-policy return at the last evaluation (mean of its episodes), per run; "
              "IQM over seeds with a 95% bootstrap interval, then mean +- sample std (n - 1; the "
              "paper's form), and the IQM of each run's mean over its last five evaluations. " +
              INTERVALS, ""]
    for task in tasks:
        lines += ["### " + task, "", "| arm | runs | IQM [95% CI] | mean +- sample std | "
                  "last five, IQM [95% CI] |", "|---|---|---|---|---|"]
        for arm in arms:
            v = final.get((task, arm))
            if not v:
                continue
            iq = st.bootstrap_interval(lambda d: st.iqm(d["x"]), {"x": v}, reps=reps)
            l5 = st.bootstrap_interval(lambda d: st.iqm(d["x"]), {"x": last5[(task, arm)]},
                                       reps=reps)
            lines.append("| %s | %d | %s | %.0f +- %.0f | %s |" % (
                arm, len(v), fmt(*iq), np.mean(v), st.sample_std(v), fmt(*l5)))
        lines.append("")

    # Normalised, across the tasks every arm of the comparison ran.
    reference = opts.get("reference") or {}
    all_task_arms = [a for a in arms if all((t, a) in final for t in tasks)]
    rnd = None
    if reference and all_task_arms and all(t in reference for t in tasks):
        if opts.get("random_csv"):
            rnd = read_random_returns(opts["random_csv"], tasks)
        elif tools.get("task_info"):
            rnd = random_returns(tools["task_info"], tasks, opts["work"])
    if rnd:
        path = os.path.join(out, "random_returns.csv")
        if not (opts.get("random_csv") and os.path.exists(path) and
                os.path.samefile(opts["random_csv"], path)):
            with open(path, "w") as f:
                f.write("task,random_return,reference_return\n")
                for t in tasks:
                    f.write("%s,%.3f,%g\n" % (t, rnd[t][0], reference[t]))
        lines += ["## Across tasks (normalised)", "",
                  "Each final return as (return - random) / (reference - random): 0 is a "
                  "uniform-random policy (its mean episode return over 50K steps of "
                  "`e2dc_task_info --rollout`), 1 is the reference, %s. IQM over every (task, "
                  "run) score, with a stratified bootstrap (runs resampled within each task)." %
                  opts.get("reference_name", "the reference"), "",
                  "| task | random | reference |", "|---|---|---|"]
        for t in tasks:
            lines.append("| %s | %.1f | %g |" % (t, rnd[t][0], reference[t]))
        lines += ["", "| arm | normalised IQM [95% CI] |", "|---|---|"]
        normed = {}
        for arm in all_task_arms:
            normed[arm] = {t: st.normalise(final[(t, arm)], rnd[t][0], reference[t])
                           for t in tasks}
            lines.append("| %s | %s |" % (arm, fmt(*st.bootstrap_interval(
                st.aggregate_iqm, normed[arm], reps=reps), digits=3)))
        lines.append("")
        # Performance profiles.
        if normed:
            allv = np.concatenate([np.concatenate(list(n.values())) for n in normed.values()])
            taus = np.linspace(min(0.0, allv.min()), max(1.0, allv.max()), 101)
            fig, ax = plt.subplots(figsize=(6.4, 4.2))
            for arm, n in normed.items():
                _, p, lo, hi = st.performance_profile(n, taus, reps=reps)
                ax.plot(taus, p, label=arm)
                ax.fill_between(taus, lo, hi, alpha=0.2)
            ax.set_xlabel("normalised final return tau (0 random, 1 %s)" %
                          opts.get("reference_short", "reference"))
            ax.set_ylabel("fraction of runs with score > tau")
            ax.set_title("%s (95%% bootstrap bands)" % ", ".join(tasks), fontsize=10)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
            fig.tight_layout()
            fig.savefig(os.path.join(out, "profile.png"), dpi=110)
            plt.close(fig)
            lines += ["Performance profiles: [profile.png](profile.png).", ""]

    # Probabilities of improvement, and the difference of the IQMs beside each.
    if opts.get("compare"):
        lines += ["## Probability of improvement", "",
                  "P(X > Y): the chance that a random run of X ends above a random run of Y on "
                  "the same task (ties count half), per task and, where a pair ran on several "
                  "tasks, averaged over them; its interval resamples both arms' runs. Beside it "
                  "the difference of the final returns' IQMs, IQM(X) - IQM(Y), whose interval "
                  "resamples seeds paired (the same seeds for both arms) where both arms ran "
                  "the same seeds. An interval that contains 0.5 (or 0) does not separate the "
                  "two. " + INTERVALS, "",
                  "| X | Y | task | P(X > Y) [95% CI] | IQM(X) - IQM(Y) [95% CI] | separated |",
                  "|---|---|---|---|---|---|"]
        for a, b in opts["compare"]:
            ts = [t for t in tasks if (t, a) in final and (t, b) in final]
            if not ts:
                lines.append("| %s | %s | - | (no task has both) | | |" % (a, b))
                continue
            rows = [[t] for t in ts] + ([ts] if len(ts) > 1 else [])
            for group in rows:
                p, lo, hi = st.improvement_interval({t: final[(t, a)] for t in group},
                                                    {t: final[(t, b)] for t in group},
                                                    reps=reps)
                sep = "X better" if lo > 0.5 else ("Y better" if hi < 0.5 else "no")
                diff = "- (tasks' returns differ in scale: see the normalised IQMs)"
                if len(group) == 1:
                    t = group[0]
                    sa, sb = by_seed[(t, a)], by_seed[(t, b)]
                    paired = sorted(sa) == sorted(sb)
                    d = st.difference_interval({t: [sa[k] for k in sorted(sa)]},
                                               {t: [sb[k] for k in sorted(sb)]},
                                               statistic=lambda s_: st.iqm(s_[t]),
                                               paired=paired, reps=reps)
                    diff = fmt(*d) + ("" if paired else " (unpaired)")
                lines.append("| %s | %s | %s | %.2f [%.2f, %.2f] | %s | %s |" % (
                    a, b, group[0] if len(group) == 1 else "mean of " + ", ".join(group),
                    p, lo, hi, diff, sep))
        lines.append("")

    # Learning curves: arms that every task has in one panel, the others (with the reference
    # arms of that task) in a second.
    for task in tasks:
        here = [a for a in arms if (task, a) in curves]
        if not here:
            continue
        extra = [a for a in here if a not in all_task_arms]
        panels = [("all tasks' arms", [a for a in here if a in all_task_arms])]
        if extra:
            panels.append(("%s only" % task, extra + [a for a in opts.get("panel_reference", [])
                                                      if a in here and a not in extra]))
        fig, axes = plt.subplots(1, len(panels), figsize=(6.4 * len(panels), 4.2), squeeze=False)
        for ax, (title, names) in zip(axes[0], panels):
            for arm in names:
                steps, p, lo, hi = curve_band(curves[(task, arm)], reps=reps, seed=0)
                ax.plot(steps, p, label="%s (%d seeds)" % (arm, len(curves[(task, arm)])))
                ax.fill_between(steps, lo, hi, alpha=0.15)
            ax.set_title("%s: %s" % (task, title))
            ax.set_xlabel("environment steps")
            ax.set_ylabel("evaluation return, IQM over seeds (95% CI)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "curves_%s.png" % task), dpi=110)
        plt.close(fig)
    drawn = [t for t in tasks if any((t, a) in curves for a in arms)]
    if drawn:
        lines += ["Learning curves (IQM over seeds, 95% bootstrap bands): " +
                  ", ".join("[%s](curves_%s.png)" % (t, t) for t in drawn) + ".", ""]

    # Distribution matching.
    if opts.get("w1_task") and (tools.get("dist_match") or opts.get("w1_csv")):
        wruns = [r for r in complete if r.task == opts["w1_task"] and r.quantile_critic]
        table = {}
        if wruns and opts.get("w1_csv"):
            per_run = read_w1(opts["w1_csv"], opts["w1_task"])
            target = os.path.join(out, "w1.csv")
            if not (os.path.exists(target) and os.path.samefile(opts["w1_csv"], target)):
                shutil.copyfile(opts["w1_csv"], target)
            for r in wruns:
                if (r.label, r.seed) in per_run:
                    table.setdefault(r.label, []).append(per_run[(r.label, r.seed)].mean(axis=0))
        elif wruns:
            with open(os.path.join(out, "w1.csv"), "w") as f:
                f.write("task,arm,seed,start_seed,w1,rollout_mean,rollout_std,critic_mean,"
                        "critic_std\n")
                for r in wruns:
                    m = w1_for(r, tools["dist_match"], opts["w1_starts"], opts["rollouts"],
                               opts["work"])
                    for i, row in enumerate(m):
                        f.write("%s,%s,%d,%d,%s\n" % (r.task, r.label, r.seed, i,
                                                      ",".join("%.4f" % x for x in row)))
                    table.setdefault(r.label, []).append(m.mean(axis=0))
        if table:
            lines += ["## Distribution matching (%s, final checkpoints)" % opts["w1_task"], "",
                      "Per run: the mean over %d start states (the task's reset with seeds "
                      "0-%d, first action tanh(mu)) of the 1-Wasserstein distance between %d "
                      "Monte-Carlo discounted returns of the stochastic policy and the critic's "
                      "quantiles; then IQM over runs with a 95%% bootstrap interval. The second "
                      "column is the Monte-Carlo return itself (the stochastic policy's "
                      "discounted return from those states), the third the critic's mean." %
                      (opts["w1_starts"], opts["w1_starts"] - 1, opts["rollouts"]), "",
                      "| arm | runs | W1, IQM [95% CI] | MC return, IQM [95% CI] | "
                      "critic mean, IQM |", "|---|---|---|---|---|"]
            for arm in arms:
                if arm not in table:
                    continue
                m = np.array(table[arm])
                w = st.bootstrap_interval(lambda d: st.iqm(d["x"]), {"x": m[:, 0]}, reps=reps)
                g = st.bootstrap_interval(lambda d: st.iqm(d["x"]), {"x": m[:, 1]}, reps=reps)
                lines.append("| %s | %d | %s | %s | %.1f |" % (
                    arm, len(m), fmt(*w, digits=1), fmt(*g, digits=1), st.iqm(m[:, 3])))
            lines += ["", "Per start state and run: [w1.csv](w1.csv).", ""]

    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
