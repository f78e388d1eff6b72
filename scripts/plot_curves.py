#!/usr/bin/python3
"""Learning curves as a PNG, from trainer CSVs or from a rosbag of the learner's stats.

    plot_curves.py OUT.png RUN.csv... [--x steps|updates|wall_s] [--label NAME]... [--title T]
    plot_curves.py OUT.png STATS.bag... [--topic /learner/stats] [--x steps|updates|wall_s]
        [--losses] [--label NAME]... [--title T]

CSVs (e2dc_train --csv: steps,updates,eval_mean,eval_std,eval_min,eval_max,eval_length,wall_s):
the evaluation return against --x. Files with the same label are seeds of one variant: their mean
at each evaluation with a band of ± the std over seeds (one file alone: ± its evaluation
episodes' std). The label of a file is its folder for the study's runs/TASK/VARIANT/seedS.csv,
else its name; --label gives one label for all files or one per file, in order. A resumed run may
repeat a row: the last one wins.

Bags (rosbag record -O stats.bag /learner/stats, e2dc/LearnerStats): recent_return (the mean
return of the last 20 exploring episodes) against transitions (--x steps, the default), updates
or wall_s (seconds since the first message); --losses adds the critic losses and alpha below.
Points before the first episode (or, for the losses, the first update) are left out.

Exit status 2, with a line saying what is wrong, for bad input: a missing or empty file, missing
columns, a value that is not a number, a bag without the topic.
"""
import argparse
import csv
import math
import os
import re
import sys

CSV_COLUMNS = ["steps", "updates", "eval_mean", "eval_std", "eval_min", "eval_max",
               "eval_length", "wall_s"]
BAG_X = {"steps": "transitions", "updates": "updates", "wall_s": "wall_s"}
X_LABELS = {"steps": "environment steps", "updates": "updates", "wall_s": "wall-clock s"}
BAG_X_LABELS = {"steps": "transitions accepted (environment steps)", "updates": "updates",
                "wall_s": "s since the first stats message"}


class InputError(Exception):
    """Bad input: the message names the file and the problem."""


def is_bag(path):
    with open(path, "rb") as f:
        return f.read(13) == b"#ROSBAG V2.0\n"


def default_label(path):
    stem = os.path.splitext(os.path.basename(path))[0]
    if re.fullmatch(r"seed\d+", stem):
        return os.path.basename(os.path.dirname(os.path.abspath(path))) or stem
    return stem


def read_csv(path, x):
    """steps -> (x, eval_mean, eval_std) of one trainer CSV; the last row of a step wins."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if not reader.fieldnames:
            raise InputError("%s: empty file (expected a header: %s)" % (
                path, ",".join(CSV_COLUMNS)))
        need = ["steps", "eval_mean", "eval_std", x]
        missing = [c for c in dict.fromkeys(need) if c not in reader.fieldnames]
        if missing:
            raise InputError("%s: missing column(s) %s (header: %s)" % (
                path, ", ".join(missing), ",".join(reader.fieldnames)))
        rows = {}
        for r in reader:
            try:
                vals = [float(r[c]) for c in ("steps", x, "eval_mean", "eval_std")]
            except (TypeError, ValueError):
                raise InputError("%s: line %d: not a number in %s" % (
                    path, reader.line_num, ",".join(str(r.get(c)) for c in need)))
            if not all(math.isfinite(v) for v in vals):
                raise InputError("%s: line %d: a value is not finite" % (path, reader.line_num))
            rows[int(vals[0])] = tuple(vals[1:])
    if not rows:
        raise InputError("%s: no data rows below the header" % path)
    return dict(sorted(rows.items()))


def read_bag(path, topic, x):
    """Lists (x, recent_return), (x, critic1, critic2) and (x, alpha) of one bag's stats."""
    import rosbag  # python3-rosbag; only bags need it

    try:
        bag = rosbag.Bag(path)
    except Exception as e:
        raise InputError("%s: not a readable bag: %s" % (path, e))
    with bag:
        topics = bag.get_type_and_topic_info().topics
        if topic not in topics:
            raise InputError("%s: no topic %s in the bag (topics: %s)" % (
                path, topic, ", ".join(sorted(topics)) or "none"))
        if topics[topic].msg_type != "e2dc/LearnerStats":
            raise InputError("%s: %s holds %s, not e2dc/LearnerStats" % (
                path, topic, topics[topic].msg_type))
        returns, losses, alphas = [], [], []
        t0 = None
        for _, m, t in bag.read_messages(topics=[topic]):
            stamp = m.header.stamp.to_sec() if m.header.stamp.to_sec() > 0 else t.to_sec()
            t0 = stamp if t0 is None else t0
            xv = stamp - t0 if x == "wall_s" else float(getattr(m, BAG_X[x]))
            if m.episodes > 0:
                returns.append((xv, m.recent_return))
            if m.updates > 0:
                losses.append((xv, m.critic1_loss, m.critic2_loss))
                alphas.append((xv, m.alpha))
    if not returns:
        raise InputError("%s: no %s message after the first episode ended" % (path, topic))
    return returns, losses, alphas


def mean_std(xs):
    m = sum(xs) / len(xs)
    return m, math.sqrt(sum((v - m) ** 2 for v in xs) / len(xs))


def plot_csvs(ax, groups, x):
    """One curve per label: mean over its files at the steps they all have, band ± std."""
    for label, curves in groups.items():
        common = sorted(set.intersection(*(set(c) for c in curves)))
        if not common:
            raise InputError("label %s: its %d files share no evaluation step" % (
                label, len(curves)))
        xs = [mean_std([c[s][0] for c in curves])[0] for s in common]
        if len(curves) > 1:
            ms = [mean_std([c[s][1] for c in curves]) for s in common]
            name = "%s (%d seeds, ± std over seeds)" % (label, len(curves))
        else:
            ms = [curves[0][s][1:] for s in common]
            name = "%s (± std over evaluation episodes)" % label
        m = [v[0] for v in ms]
        ax.plot(xs, m, marker="o", markersize=2.5, label=name)
        ax.fill_between(xs, [a - b for a, b in zip(m, (v[1] for v in ms))],
                        [a + b for a, b in zip(m, (v[1] for v in ms))], alpha=0.2)
    ax.set_ylabel("evaluation return (deterministic)")


def plot_bags(axes, runs, losses):
    colors = {}
    for label, (returns, crit, alphas) in runs:
        first = label not in colors
        color = colors.setdefault(label, "C%d" % (len(colors) % 10))
        ax = axes[0]
        ax.plot(*zip(*returns), color=color, label=label if first else None)
        if losses and crit:
            xs = [p[0] for p in crit]
            axes[1].plot(xs, [p[1] for p in crit], color=color,
                         label="%s critic 1" % label if first else None)
            axes[1].plot(xs, [p[2] for p in crit], color=color, linestyle="--",
                         label="%s critic 2" % label if first else None)
            axes[2].plot(*zip(*alphas), color=color, label=label if first else None)
    axes[0].set_ylabel("recent return (last 20 episodes)")
    if losses:
        axes[1].set_ylabel("critic loss")
        axes[2].set_ylabel("alpha")
        for ax, values in ((axes[1], [v for _, (_, c, _) in runs for p in c for v in p[1:]]),
                           (axes[2], [p[1] for _, (_, _, a) in runs for p in a])):
            if values and min(values) > 0:  # they span decades
                ax.set_yscale("log")
        axes[1].legend(fontsize=7)


def parse_args(argv):
    p = argparse.ArgumentParser(prog="plot_curves.py",
                                description="Learning curves from trainer CSVs or a stats bag.")
    p.add_argument("out", metavar="OUT.png")
    p.add_argument("inputs", metavar="INPUT", nargs="+", help="trainer CSVs or rosbags")
    p.add_argument("--x", choices=sorted(BAG_X), default="steps",
                   help="x axis (bags: steps are the transitions accepted)")
    p.add_argument("--topic", default="/learner/stats", help="bags: the LearnerStats topic")
    p.add_argument("--label", action="append", default=[],
                   help="one label for all inputs, or one per input in order")
    p.add_argument("--losses", action="store_true", help="bags: critic losses and alpha too")
    p.add_argument("--title", default="")
    return p.parse_args(argv)


def run(args):
    if not args.out.lower().endswith(".png"):
        raise InputError("%s: the output must be a .png file" % args.out)
    out_dir = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(out_dir):
        raise InputError("%s: no such folder for the output" % out_dir)
    if len(args.label) not in (0, 1, len(args.inputs)):
        raise InputError("%d labels for %d inputs: give one, or one per input" % (
            len(args.label), len(args.inputs)))
    labels = (args.label * len(args.inputs) if len(args.label) == 1 else args.label or
              [default_label(p) for p in args.inputs])
    for path in args.inputs:
        if not os.path.isfile(path):
            raise InputError("%s: no such file" % path)
        if os.path.getsize(path) == 0:
            raise InputError("%s: empty file" % path)
    bags = [is_bag(p) for p in args.inputs]
    for path, bag in zip(args.inputs, bags):
        if path.endswith(".bag") and not bag:
            raise InputError("%s: not a rosbag (no #ROSBAG V2.0 header)" % path)
    if any(bags) and not all(bags):
        raise InputError("both CSVs and bags given: they plot different returns, plot them apart")
    if args.losses and not bags[0]:
        raise InputError("--losses needs bags (the CSVs hold evaluations only)")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if bags[0]:
        runs = [(label, read_bag(p, args.topic, args.x)) for label, p in zip(labels, args.inputs)]
        rows = 3 if args.losses else 1
        fig, axes = plt.subplots(rows, 1, figsize=(6.4, 2.4 + 1.8 * rows), sharex=True,
                                 squeeze=False)
        axes = axes[:, 0]
        plot_bags(axes, runs, args.losses)
        what = "%d bag(s), %s" % (len(runs), args.topic)
    else:
        groups = {}
        for label, p in zip(labels, args.inputs):
            groups.setdefault(label, []).append(read_csv(p, args.x))
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        axes = [ax]
        plot_csvs(ax, groups, args.x)
        what = "%d CSV(s), %d label(s)" % (len(args.inputs), len(groups))
    axes[0].set_title(args.title or "learning curve")
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel((BAG_X_LABELS if bags[0] else X_LABELS)[args.x])
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    plt.close(fig)
    print("plot_curves.py: %s -> %s" % (what, args.out))


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        run(args)
    except (InputError, OSError) as e:
        print("plot_curves.py: error: %s" % e, file=sys.stderr)
        return 2
    except UnicodeDecodeError as e:
        print("plot_curves.py: error: an input is neither a text CSV nor a bag: %s" % e,
              file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
