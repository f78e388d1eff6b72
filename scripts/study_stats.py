#!/usr/bin/python3
"""Interval estimates for few-seed RL comparisons, in plain numpy (after Agarwal et al., "Deep RL
at the Edge of the Statistical Precipice", NeurIPS 2021): the interquartile mean (IQM), stratified
bootstrap confidence intervals, the probability of improvement and performance profiles.

Scores are dicts task -> 1-D array of per-run scores (one per seed). "Stratified" means that a
bootstrap replicate resamples the runs of each task with replacement, separately, so every task
keeps its number of runs. `python3 study_stats.py --self-test` checks the estimators on cases with
known answers (test/unit/study_stats_test.cpp runs it).
"""
import sys

import numpy as np


def iqm(x):
    """Mean of the middle half: drop the lowest and highest floor(n/4) values (scipy's
    trim_mean(x, 0.25), which rliable uses)."""
    x = np.sort(np.asarray(x, dtype=float).ravel())
    cut = int(0.25 * x.size)
    return float(np.mean(x[cut:x.size - cut]))


def _resample(scores, rng):
    return {t: v[rng.integers(0, v.size, v.size)] for t, v in scores.items()}


def _as_arrays(scores):
    out = {t: np.asarray(v, dtype=float).ravel() for t, v in scores.items()}
    for t, v in out.items():
        if v.size == 0:
            raise ValueError("no runs for task %s" % t)
    return out


def bootstrap_interval(statistic, scores, reps=2000, alpha=0.05, seed=0):
    """statistic(dict task -> array) -> float; its point estimate and the percentile interval
    of `reps` stratified bootstrap replicates."""
    scores = _as_arrays(scores)
    rng = np.random.default_rng(seed)
    point = statistic(scores)
    reps_ = np.array([statistic(_resample(scores, rng)) for _ in range(reps)])
    lo, hi = np.percentile(reps_, [100 * alpha / 2, 100 * (1 - alpha / 2)])
    return point, float(lo), float(hi)


def aggregate_iqm(scores):
    """IQM over every (task, run) score together."""
    return iqm(np.concatenate([v for v in scores.values()]))


def probability_of_improvement(x, y):
    """P(X > Y) averaged over tasks: per task the Mann-Whitney statistic, the fraction of run
    pairs (i, j) with x_i > y_j, ties counting one half."""
    ps = []
    for t in x:
        a = np.asarray(x[t], dtype=float)[:, None]
        b = np.asarray(y[t], dtype=float)[None, :]
        ps.append(float(np.mean((a > b) + 0.5 * (a == b))))
    return float(np.mean(ps))


def improvement_interval(x, y, reps=2000, alpha=0.05, seed=0):
    """P(X > Y) with a stratified bootstrap interval that resamples both arms' runs per task."""
    x, y = _as_arrays(x), _as_arrays(y)
    if set(x) != set(y):
        raise ValueError("the arms have different tasks: %s vs %s" % (sorted(x), sorted(y)))
    rng = np.random.default_rng(seed)
    point = probability_of_improvement(x, y)
    reps_ = np.array([probability_of_improvement(_resample(x, rng), _resample(y, rng))
                      for _ in range(reps)])
    lo, hi = np.percentile(reps_, [100 * alpha / 2, 100 * (1 - alpha / 2)])
    return point, float(lo), float(hi)


def performance_profile(scores, taus, reps=2000, alpha=0.05, seed=0):
    """Fraction of all runs (every task's runs, each task weighted equally) whose score exceeds
    each tau, with stratified bootstrap bands: (taus, fraction, lo, hi)."""
    scores = _as_arrays(scores)
    taus = np.asarray(taus, dtype=float)

    def profile(s):
        return np.mean([np.mean(v[:, None] > taus[None, :], axis=0) for v in s.values()], axis=0)

    rng = np.random.default_rng(seed)
    point = profile(scores)
    reps_ = np.array([profile(_resample(scores, rng)) for _ in range(reps)])
    lo, hi = np.percentile(reps_, [100 * alpha / 2, 100 * (1 - alpha / 2)], axis=0)
    return taus, point, lo, hi


def normalise(score, random_score, reference_score):
    """0 at the uniform-random policy's return, 1 at the reference's."""
    return (np.asarray(score, dtype=float) - random_score) / (reference_score - random_score)


def self_test():
    ok = True

    def check(name, cond):
        nonlocal ok
        print("%s: %s" % ("ok  " if cond else "FAIL", name))
        ok = ok and bool(cond)

    check("iqm of 1..8 drops two at each end", iqm([8, 1, 7, 2, 6, 3, 5, 4]) == 4.5)
    check("iqm of 5 values keeps the middle 3", iqm([100, 1, 2, 3, -50]) == 2.0)
    check("iqm of 3 values is the mean (nothing to drop)", iqm([1, 2, 6]) == 3.0)
    check("p(x > y) all greater", probability_of_improvement({"a": [3, 4]}, {"a": [1, 2]}) == 1.0)
    check("p(x > y) ties count half", probability_of_improvement({"a": [1, 1]}, {"a": [1, 1]}) == 0.5)
    # Task a: x wins 3 of 4 pairs; task b: x loses every pair: mean 0.375.
    p = probability_of_improvement({"a": [2, 4], "b": [0, 0]}, {"a": [1, 3], "b": [5, 6]})
    check("p(x > y) averages tasks", p == 0.375)
    point, lo, hi = bootstrap_interval(lambda s: iqm(s["a"]), {"a": np.arange(20.0)}, seed=1)
    check("interval brackets the point estimate", lo <= point <= hi and lo < hi)
    again = bootstrap_interval(lambda s: iqm(s["a"]), {"a": np.arange(20.0)}, seed=1)
    check("bootstrap is deterministic for a seed", again == (point, lo, hi))
    # Stratified: a task with one run always keeps it, so a constant task stays constant.
    point, lo, hi = bootstrap_interval(aggregate_iqm, {"a": [7.0], "b": [7.0, 7.0, 7.0]})
    check("stratified resampling keeps each task's runs", point == lo == hi == 7.0)
    # Identical arms: P = 0.5 and the interval contains it.
    rng = np.random.default_rng(3)
    arm = {"a": rng.normal(size=5), "b": rng.normal(size=5)}
    point, lo, hi = improvement_interval(arm, arm)
    check("an arm against itself: P 0.5 inside its interval", point == 0.5 and lo <= 0.5 <= hi)
    far = {t: v + 100 for t, v in arm.items()}
    point, lo, hi = improvement_interval(far, arm)
    check("a far better arm: P 1 and interval [1, 1]", point == lo == hi == 1.0)
    taus, frac, flo, fhi = performance_profile({"a": [0.0, 1.0], "b": [2.0, 3.0]}, [0.5, 2.5])
    check("profile: fraction above tau per task, tasks averaged",
          np.allclose(frac, [0.75, 0.25]) and np.all(flo <= frac) and np.all(frac <= fhi))
    check("normalise: random 0, reference 1", np.allclose(normalise([10, 110], 10, 110), [0, 1]))
    return ok


if __name__ == "__main__":
    if sys.argv[1:] == ["--self-test"]:
        sys.exit(0 if self_test() else 1)
    sys.exit("usage: study_stats.py --self-test (the functions are for scripts/study.py)")
