"""Aggregates over seeds as rliable (Agarwal et al., 2021) and CORL report them: mean, std (numpy's, ddof=0),
the interquartile mean (IQM: the mean of the middle half of the seeds, what scipy.stats.trim_mean(x, 0.25)
gives) with a 95% percentile-bootstrap interval over seeds, and "percent of oracle" (IQM / oracle IQM)
with its interval. The bootstrap is seeded: the same scores give the same interval on every run."""
from collections import namedtuple

import numpy as np

RESAMPLES = 2000  # rliable's default is 2000 for its interval estimates
LEVEL = 0.95
SEED = 0

# values: the seed scores themselves (sorted), for percent_of_oracle and the report's JSON
Aggregate = namedtuple("Aggregate", "mean std n iqm low high values")


def iqm(values, axis=-1):
    """Mean of what is left once int(n / 4) values are cut from each end (scipy's trim_mean rule)."""
    x = np.sort(np.asarray(values, dtype=np.float64), axis=axis)
    n = x.shape[axis]
    cut = int(0.25 * n)
    return np.take(x, np.arange(cut, n - cut), axis=axis).mean(axis=axis)


def _resampled_iqm(rng, values):
    """IQM of each of RESAMPLES resamples (with replacement) of the seeds."""
    v = np.asarray(values, dtype=np.float64)
    return iqm(v[rng.integers(0, len(v), size=(RESAMPLES, len(v)))], axis=1)


def _interval(samples):
    tail = 100 * (1 - LEVEL) / 2
    low, high = np.percentile(samples, [tail, 100 - tail])
    return float(low), float(high)


def aggregate(values):
    """Mean, std, n, IQM and its 95% bootstrap interval of one cell's seed scores; None when there are none.
    One seed has no spread: its interval is the point itself."""
    if not values:
        return None
    v = sorted(float(x) for x in values)
    low, high = _interval(_resampled_iqm(np.random.default_rng(SEED), v))
    return Aggregate(float(np.mean(v)), float(np.std(v)), len(v), float(iqm(v)), low, high, tuple(v))


def percent_of_oracle(method, oracle):
    """(percent, low, high): 100 * IQM(method) / IQM(oracle), the interval from resampling the method's and the
    oracle's seeds independently (they are separate trainings). None when the oracle's IQM is not positive."""
    if method is None or oracle is None or not oracle.iqm > 0:
        return None
    rng = np.random.default_rng(SEED)
    ours, theirs = _resampled_iqm(rng, method.values), _resampled_iqm(rng, oracle.values)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = 100 * ours / theirs
    low, high = _interval(ratio[np.isfinite(ratio)])
    return 100 * method.iqm / oracle.iqm, low, high
