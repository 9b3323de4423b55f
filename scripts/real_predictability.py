#!/usr/bin/env python3
"""How well anything can repair a gap in a Franka torque from what a repair node has
(docs/results/real/predictability.md).

For each dropped joint j and each of the five bags held out in turn, a model fitted on the other four predicts
what hold-last or interpolation leaves over, and its pooled RMSE over the baseline's is written:
1. one-step gaps, every step t: tau_j(t) - tau_j(t-1) (hold-last's miss) and tau_j(t) - (tau_j(t-1) + tau_j(t+1))
   / 2 (interpolation's), from the other joints' torques, the positions and the velocities (their changes t-2..t+2,
   their values at t) and j's own changes before the gap (and after it, for interpolation). The future steps are
   given in both views, so a causal repair has less.
2. gaps of L steps (1, 2, 5, 10), every placement: what interpolation over the gap misses at each of its steps,
   from what corimp_seq reads (the other joints', the positions' and the velocities' deviations from their own
   line over the gap, where in the gap the step is) plus the raw state and j's slopes at both edges.
Two models: ridge regression and scikit-learn's gradient-boosted trees. Reads ../shared/data/real with python rosbag.

  /usr/bin/python3 scripts/real_predictability.py [--out docs/results/real/predictability.md]"""
import argparse
import pathlib

import numpy as np
import rosbag
from sklearn.ensemble import HistGradientBoostingRegressor
from sklearn.linear_model import Ridge
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

REAL = pathlib.Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "real"
BAGS = ["pih_1", "pih_2", "pih_3", "pih_back_2", "pih_back_3"]
DROPPED = ([0, 1], [1, 3])  # the live replays' two settings (block 0.5 dims 0,1; block 0.3 dims 1,3)
GAP_LENGTHS = (1, 2, 5, 10)
MODELS = {
    "ridge": lambda: make_pipeline(StandardScaler(), Ridge(1.0)),
    "boosted trees": lambda: HistGradientBoostingRegressor(max_iter=300, learning_rate=0.05, random_state=0),
}
HEADER = """# How far a gap can be repaired from what a node has

`scripts/real_predictability.py` (written by it). A model of what the baseline misses is fitted on four Franka bags
and tested on the fifth, each bag held out once; the numbers are its pooled RMSE over the baseline's. Models: ridge
regression (penalty 1 on standardised inputs) and scikit-learn's HistGradientBoostingRegressor (300 trees,
learning rate 0.05). One fit per bag; no seeds.

## One-step gaps

Every step of a dropped joint, from the other joints' torques, the positions and velocities (their changes from
t-2 to t+2 and their values at t) and the joint's own changes before t, and for interpolation after t too. Future
steps are given in both rows, so a causal repair has less.

"""
GAPS = """
## Gaps of L steps, against interpolation

Every placement of a gap of L steps in each bag, every step in it. The model reads what corimp_seq reads (the other
joints', the positions' and the velocities' deviations from their own straight line over the gap, and where in the
gap the step is), the raw positions and velocities, and the joint's slopes at both edges of the gap. "both": pooled
over the setting's two joints.

"""


def load(name):
    q, v, e = [], [], []
    for _, m, _ in rosbag.Bag(str(REAL / f"franka_panda_gpmpc_{name}.bag")).read_messages(
            topics=["/franka_state_controller/joint_states"]):
        q.append(m.position)
        v.append(m.velocity)
        e.append(m.effort)
    return np.array(q), np.array(v), np.array(e)


def step_features(q, v, e, dropped, j, view):
    """Inputs and target of a one-step gap at every step t in [3, n-3) of one bag."""
    n = len(e)
    t = np.arange(3, n - 3)
    change = lambda a, lag: a[t + lag] - a[t + lag - 1]  # the step ending at t + lag
    observed = [k for k in range(e.shape[1]) if k not in dropped]
    x = [change(a, lag) for a in (q, v, e[:, observed]) for lag in (-1, 0, 1, 2)] + [q[t], v[t]]
    x.append(np.stack([change(e[:, j], -1), change(e[:, j], -2)], axis=1))  # j before the gap
    if view == "hold":
        y = e[t, j] - e[t - 1, j]
    else:
        x.append(np.stack([change(e[:, j], 2), change(e[:, j], 3)], axis=1))  # j after it
        y = e[t, j] - 0.5 * (e[t - 1, j] + e[t + 1, j])
    return np.hstack(x), y


def gap_features(q, v, e, dropped, j, length):
    """Inputs and interpolation's miss at every step of every gap [g, g + length) with two observed rows either
    side."""
    observed = [k for k in range(e.shape[1]) if k not in dropped]
    g = np.arange(2, len(e) - length - 2)
    p, n = g - 1, g + length  # the gap's observed neighbours
    xs, ys = [], []
    for offset in range(length):
        t = g + offset
        w = ((t - p) / (n - p))[:, None]
        line = lambda a: (1 - w) * a[p] + w * a[n]
        xs.append(np.hstack([e[t][:, observed] - line(e[:, observed]), q[t] - line(q), v[t] - line(v), q[t], v[t], w,
                             (e[p, j] - e[p - 1, j])[:, None], (e[n + 1, j] - e[n, j])[:, None]]))
        ys.append(e[t, j] - line(e[:, [j]])[:, 0])
    return np.vstack(xs), np.concatenate(ys)


def held_out(logs, make_features, make_model):
    """(squared miss of the model, squared miss of the baseline), summed over every bag held out once."""
    data = {name: make_features(*logs[name]) for name in BAGS}
    miss, base = 0.0, 0.0
    for held in BAGS:
        x = np.vstack([data[name][0] for name in BAGS if name != held])
        y = np.concatenate([data[name][1] for name in BAGS if name != held])
        xt, yt = data[held]
        miss += ((yt - make_model().fit(x, y).predict(xt))**2).sum()
        base += (yt**2).sum()
    return miss, base


def table(header, rows):
    return [f"| {' | '.join(header)} |", "|" + "---|" * len(header)] + [f"| {' | '.join(r)} |" for r in rows]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, help="write the tables here as markdown")
    args = parser.parse_args()
    logs = {name: load(name) for name in BAGS}
    ratio = lambda sums: f"{np.sqrt(sums[0] / sums[1]):.2f}"

    steps = []
    for dropped in DROPPED:
        for j in dropped:
            for view, baseline in (("hold", "hold-last"), ("interpolate", "interpolation")):
                sums = [held_out(logs, lambda q, v, e: step_features(q, v, e, dropped, j, view), make)
                        for make in MODELS.values()]
                steps.append([f"{dropped[0]}, {dropped[1]}", f"panda_joint{j + 1}", baseline] + list(map(ratio, sums)))
                print(steps[-1], flush=True)

    gaps = []
    for dropped in DROPPED:
        for length in GAP_LENGTHS:
            row = [f"{dropped[0]}, {dropped[1]}", str(length)]
            for make in MODELS.values():
                per_joint = [held_out(logs, lambda q, v, e: gap_features(q, v, e, dropped, j, length), make)
                             for j in dropped]
                row += [ratio(s) for s in per_joint] + [ratio(np.sum(per_joint, axis=0))]
            gaps.append(row)
            print(gaps[-1], flush=True)

    # White measurement noise on a smooth torque makes successive one-step changes correlate at -0.5.
    noise = []
    for j in sorted({j for dims in DROPPED for j in dims}):
        changes = [np.diff(logs[name][2][:, j]) for name in BAGS]
        noise.append([f"panda_joint{j + 1}"] + [f"{np.corrcoef(c[1:], c[:-1])[0, 1]:+.2f}" for c in changes])

    lines = table(["dims dropped", "joint", "baseline", *MODELS], steps)
    lines += [GAPS.rstrip("\n") + "\n"] + table(["dims dropped", "L"] + [f"{m}: {what}" for m in MODELS
                                                     for what in ("first joint", "second joint", "both")], gaps)
    lines += ["", "## Noise", "", "Correlation of successive one-step torque changes, per bag (white noise on a "
              "smooth torque alone gives -0.5):", ""] + table(["joint", *BAGS], noise)
    print("\n".join(lines[-len(noise) - 2:]))
    if args.out:
        args.out.write_text(HEADER + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
