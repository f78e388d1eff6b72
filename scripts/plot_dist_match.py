#!/usr/bin/python3
"""Draws the CSV of e2dc_dist_match: a histogram of the Monte-Carlo rollout returns and the critic's
quantile distribution (its N equal-weight atoms as a histogram on the same bins), with both CDFs
on a second axis. Headless (Agg).

usage: plot_dist_match.py RESULT.csv OUT.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    meta, returns, quantiles = [], [], []
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                meta.append(line[1:].strip())
            else:
                rows.append(line)
    for row in csv.DictReader(rows):
        if row["kind"] == "rollout":
            returns.append(float(row["value"]))
        elif row["kind"] == "critic":
            quantiles.append(float(row["value"]))
    return meta, np.array(returns), np.array(quantiles)


def title(meta):
    """The tool's '#' lines: a description, then key=value numbers; long lines are wrapped."""
    words = []
    for w in " ".join(meta).split():
        key, _, value = w.partition("=")
        try:
            words.append("%s=%.4g" % (key, float(value)) if "." in value else w)
        except ValueError:
            words.append(w)
    lines, line = [], ""
    for w in words:
        if line and len(line) + len(w) > 110:
            lines.append(line)
            line = ""
        line = (line + " " + w).strip()
    return "\n".join(lines + [line])


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    meta, returns, quantiles = read(argv[1])
    if returns.size == 0 or quantiles.size == 0:
        sys.stderr.write("plot_dist_match.py: %s has no rollout or no critic rows\n" % argv[1])
        return 1
    lo = min(returns.min(), quantiles.min())
    hi = max(returns.max(), quantiles.max())
    if hi - lo < 1e-9:
        lo, hi = lo - 0.5, hi + 0.5
    bins = np.linspace(lo, hi, 41)
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.hist(returns, bins=bins, density=True, alpha=0.5, color="tab:blue",
            label="rollouts (R=%d)" % returns.size)
    ax.hist(quantiles, bins=bins, density=True, alpha=0.5, color="tab:orange",
            label="critic min(Z1,Z2) atoms (N=%d)" % quantiles.size)
    ax.set_xlabel("discounted return")
    ax.set_ylabel("density")
    cdf = ax.twinx()
    r = np.sort(returns)
    q = np.sort(quantiles)
    cdf.step(np.r_[lo, r, hi], np.r_[0, np.arange(1, r.size + 1) / r.size, 1], where="post",
             color="tab:blue", label="rollout CDF")
    cdf.step(np.r_[lo, q, hi], np.r_[0, np.arange(1, q.size + 1) / q.size, 1], where="post",
             color="tab:orange", label="critic CDF")
    cdf.set_ylim(0, 1.02)
    cdf.set_ylabel("CDF")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = cdf.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="upper left", fontsize=8)
    ax.set_title(title(meta), fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
