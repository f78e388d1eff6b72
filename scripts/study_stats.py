#!/usr/bin/python3
"""Interval estimates for few-seed RL comparisons, in plain numpy (after Agarwal et al., "Deep RL
at the Edge of the Statistical Precipice", NeurIPS 2021): the interquartile mean (IQM), stratified
bootstrap confidence intervals, the probability of improvement and performance profiles.

Scores are dicts task -> 1-D array of per-run scores (one per seed). "Stratified" means that a
bootstrap replicate resamples the runs of each task with replacement, separately, so every task
keeps its number of runs. With few runs the bootstrap distribution is enumerated exactly: every
distinct resample with its multinomial probability (five seeds of one task have 126), so an
interval is the same on every call; beyond EXACT_LIMIT distinct resamples it is drawn at random
DEFAULT_REPS times. Intervals are percentile intervals of that distribution.
`python3 study_stats.py --self-test` checks the estimators on cases with known answers
(test/unit/study_smoke_test.cpp runs it).
"""
import itertools
import math
import sys

import numpy as np


def iqm(x):
    """Mean of the middle half: drop the lowest and highest floor(n/4) values (scipy's
    trim_mean(x, 0.25), which rliable uses)."""
    x = np.sort(np.asarray(x, dtype=float).ravel())
    cut = int(0.25 * x.size)
    return float(np.mean(x[cut:x.size - cut]))


# Resamples are enumerated exactly when there are at most this many distinct ones (with five
# runs per stratum: 126 for one stratum, 15,876 for two), else drawn at random DEFAULT_REPS times.
EXACT_LIMIT = 200000
DEFAULT_REPS = 20000


def multisets(n):
    """Every distinct resample with replacement of n runs out of n: (index array, probability).
    There are C(2n - 1, n) of them (126 for n = 5); the probabilities are multinomial and sum
    to 1."""
    out = []

    def rec(i, left, counts):
        if i == n - 1:
            counts.append(left)
            c = np.array(counts)
            prob = math.factorial(n) / np.prod([math.factorial(k) for k in c]) / n ** n
            out.append((np.repeat(np.arange(n), c), float(prob)))
            counts.pop()
            return
        for k in range(left, -1, -1):
            counts.append(k)
            rec(i + 1, left - k, counts)
            counts.pop()

    rec(0, n, [])
    return out


def distinct_resamples(sizes):
    """How many distinct stratified resamples strata of these run counts have."""
    return int(np.prod([math.comb(2 * n - 1, n) for n in sizes], dtype=object))


def resamples(sizes, reps=DEFAULT_REPS, seed=0, exact_limit=EXACT_LIMIT):
    """Stratified bootstrap resamples of strata with these run counts: a list of (tuple of one
    index array per stratum, weight). Every distinct resample with its probability when there
    are at most exact_limit of them (the bootstrap distribution itself, the same on every
    call), else `reps` random draws of weight 1 / reps."""
    if distinct_resamples(sizes) <= exact_limit:
        out = []
        for combo in itertools.product(*(multisets(n) for n in sizes)):
            out.append((tuple(idx for idx, _ in combo), float(np.prod([w for _, w in combo]))))
        return out
    rng = np.random.default_rng(seed)
    return [(tuple(rng.integers(0, n, n) for n in sizes), 1.0 / reps) for _ in range(reps)]


def weighted_interval(values, weights, alpha=0.05):
    """The alpha / 2 and 1 - alpha / 2 quantiles of a discrete distribution (the smallest value
    whose cumulative weight reaches each level), per column for 2-D values."""
    values = np.asarray(values, dtype=float)
    weights = np.asarray(weights, dtype=float)
    cols = values.reshape(values.shape[0], -1)
    lo, hi = [], []
    for j in range(cols.shape[1]):
        order = np.argsort(cols[:, j], kind="stable")
        v = cols[order, j]
        c = np.cumsum(weights[order])
        c /= c[-1]
        pick = [v[min(int(np.searchsorted(c, q - 1e-12, side="left")), v.size - 1)]
                for q in (alpha / 2, 1 - alpha / 2)]
        lo.append(pick[0])
        hi.append(pick[1])
    shape = values.shape[1:]
    if not shape:
        return float(lo[0]), float(hi[0])
    return np.array(lo).reshape(shape), np.array(hi).reshape(shape)


def _as_arrays(scores):
    out = {t: np.asarray(v, dtype=float).ravel() for t, v in scores.items()}
    for t, v in out.items():
        if v.size == 0:
            raise ValueError("no runs for task %s" % t)
    return out


def _bootstrap(statistic, strata, reps, alpha, seed):
    """statistic(list of arrays) -> value; its point estimate and interval over the stratified
    resamples of `strata` (a list of arrays)."""
    point = statistic(strata)
    draws = resamples([v.size for v in strata], reps=reps, seed=seed)
    values = np.array([statistic([v[i] for v, i in zip(strata, idx)]) for idx, _ in draws])
    lo, hi = weighted_interval(values, [w for _, w in draws], alpha)
    return point, lo, hi


def bootstrap_interval(statistic, scores, reps=DEFAULT_REPS, alpha=0.05, seed=0):
    """statistic(dict task -> array) -> float; its point estimate and the percentile interval of
    the stratified bootstrap (exact when small enough, else `reps` draws)."""
    scores = _as_arrays(scores)
    tasks = list(scores)
    return _bootstrap(lambda s: statistic(dict(zip(tasks, s))), [scores[t] for t in tasks],
                      reps, alpha, seed)


def aggregate_iqm(scores):
    """IQM over every (task, run) score together."""
    return iqm(np.concatenate([v for v in scores.values()]))


def probability_of_improvement(x, y):
    """P(X > Y) averaged over tasks: per task the Mann-Whitney statistic, the fraction of run
    pairs (i, j) with x_i > y_j, ties counting one half."""
    return float(np.mean(list(per_task_improvement(x, y).values())))


def per_task_improvement(x, y):
    """P(X > Y) of each task: {task: fraction of run pairs with x_i > y_j, ties half}."""
    ps = {}
    for t in x:
        a = np.asarray(x[t], dtype=float)[:, None]
        b = np.asarray(y[t], dtype=float)[None, :]
        ps[t] = float(np.mean((a > b) + 0.5 * (a == b)))
    return ps


def _same_tasks(x, y):
    if set(x) != set(y):
        raise ValueError("the arms have different tasks: %s vs %s" % (sorted(x), sorted(y)))


def improvement_interval(x, y, reps=DEFAULT_REPS, alpha=0.05, seed=0):
    """P(X > Y) with a stratified bootstrap interval that resamples both arms' runs per task,
    independently (the arms' runs are not paired)."""
    x, y = _as_arrays(x), _as_arrays(y)
    _same_tasks(x, y)
    tasks = list(x)
    k = len(tasks)

    def stat(s):
        return probability_of_improvement(dict(zip(tasks, s[:k])), dict(zip(tasks, s[k:])))

    return _bootstrap(stat, [x[t] for t in tasks] + [y[t] for t in tasks], reps, alpha, seed)


def difference_interval(x, y, statistic=aggregate_iqm, paired=True, reps=DEFAULT_REPS,
                        alpha=0.05, seed=0):
    """statistic(X) - statistic(Y) with a stratified bootstrap interval. Paired: the runs of a
    task are the same seeds in the same order in both arms, and a resample draws the same seeds
    for both (the difference of IQMs over resampled seed sets); else each arm's runs are
    resampled on their own."""
    x, y = _as_arrays(x), _as_arrays(y)
    _same_tasks(x, y)
    tasks = list(x)
    k = len(tasks)
    if paired:
        for t in tasks:
            if x[t].size != y[t].size:
                raise ValueError("paired arms need as many runs per task: %s has %d and %d"
                                 % (t, x[t].size, y[t].size))
        draws = resamples([x[t].size for t in tasks], reps=reps, seed=seed)

        def stat_idx(idx):
            return (statistic({t: x[t][i] for t, i in zip(tasks, idx)}) -
                    statistic({t: y[t][i] for t, i in zip(tasks, idx)}))

        point = statistic(x) - statistic(y)
        values = np.array([stat_idx(idx) for idx, _ in draws])
        lo, hi = weighted_interval(values, [w for _, w in draws], alpha)
        return point, lo, hi

    def stat(s):
        return statistic(dict(zip(tasks, s[:k]))) - statistic(dict(zip(tasks, s[k:])))

    return _bootstrap(stat, [x[t] for t in tasks] + [y[t] for t in tasks], reps, alpha, seed)


def performance_profile(scores, taus, reps=DEFAULT_REPS, alpha=0.05, seed=0):
    """Fraction of all runs (every task's runs, each task weighted equally) whose score exceeds
    each tau, with stratified bootstrap bands: (taus, fraction, lo, hi)."""
    scores = _as_arrays(scores)
    taus = np.asarray(taus, dtype=float)
    tasks = list(scores)

    def profile(s):
        return np.mean([np.mean(v[:, None] > taus[None, :], axis=0) for v in s], axis=0)

    point, lo, hi = _bootstrap(profile, [scores[t] for t in tasks], reps, alpha, seed)
    return taus, point, lo, hi


def sample_std(x):
    """The sample standard deviation (n - 1 in the denominator)."""
    x = np.asarray(x, dtype=float).ravel()
    return float(np.std(x, ddof=1)) if x.size > 1 else float("nan")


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
    # The exact bootstrap.
    two = {tuple(i): w for i, w in multisets(2)}
    check("two runs: resamples {a,a} 1/4, {a,b} 1/2, {b,b} 1/4",
          two == {(0, 0): 0.25, (0, 1): 0.5, (1, 1): 0.25})
    five = multisets(5)
    check("five runs: 126 distinct resamples, probabilities summing to 1",
          len(five) == 126 == distinct_resamples([5]) and abs(sum(w for _, w in five) - 1) < 1e-12
          and all(i.size == 5 for i, _ in five))
    check("the exact distribution is used up to EXACT_LIMIT resamples",
          len(resamples([5, 5])) == 126 ** 2 and len(resamples([5, 5, 5])) == DEFAULT_REPS)
    # Mean of [0, 1]: 0 w.p. 1/4, 0.5 w.p. 1/2, 1 w.p. 1/4.
    mean = lambda d: float(np.mean(d["x"]))  # noqa: E731
    check("exact interval of the mean of two runs",
          bootstrap_interval(mean, {"x": [0.0, 1.0]}) == (0.5, 0.0, 1.0) and
          bootstrap_interval(mean, {"x": [0.0, 1.0]}, alpha=0.6) == (0.5, 0.5, 0.5))
    x5 = [3.0, 9.0, 1.0, 7.0, 4.0]
    check("an exact interval does not depend on the seed",
          bootstrap_interval(lambda d: iqm(d["x"]), {"x": x5}, seed=1) ==
          bootstrap_interval(lambda d: iqm(d["x"]), {"x": x5}, seed=2))
    # Random draws approach the exact probabilities (20,000 draws: 5 sigma is about 0.007).
    freq = {}
    for idx, w in resamples([5], exact_limit=0):
        key = tuple(np.sort(idx[0]))
        freq[key] = freq.get(key, 0.0) + w
    check("random resamples match the exact probabilities",
          max(abs(freq.get(tuple(i), 0.0) - w) for i, w in five) < 0.007)
    # Paired by seed: Y is X minus 10 on every seed, so every paired resample differs by 10.
    xs = {"a": np.array(x5), "b": np.array(x5) * 2}
    ys = {t: v - 10 for t, v in xs.items()}
    check("paired difference of identical seeds shifted by 10 is [10, 10]",
          np.allclose(difference_interval(xs, ys), (10, 10, 10)))
    d, lo, hi = difference_interval({"a": xs["a"]}, {"a": ys["a"]}, paired=False)
    check("unpaired, the same difference has the arms' own spread: [5.33, 14.67]",
          d == 10 and abs(lo - 16 / 3) < 1e-9 and abs(hi - 44 / 3) < 1e-9)
    check("per-task P(X > Y) keeps the split that the average hides",
          per_task_improvement({"a": [2, 4], "b": [0, 0]}, {"a": [1, 3], "b": [5, 6]}) ==
          {"a": 0.75, "b": 0.0})
    check("sample std divides by n - 1",
          abs(sample_std([1, 2, 3, 4]) - 1.2909944487358056) < 1e-12)
    return ok


if __name__ == "__main__":
    if sys.argv[1:] == ["--self-test"]:
        sys.exit(0 if self_test() else 1)
    sys.exit("usage: study_stats.py --self-test (the functions are for scripts/study.py)")
