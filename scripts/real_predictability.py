#!/usr/bin/env python3
"""How well anything can repair a one-step gap in a Franka torque from what a repair node has
(docs/results/real/predictability.md).

For each dropped joint j and each of the five bags held out in turn, a model fitted on the other four predicts,
at every step t, what hold-last and interpolation leave over:
- hold:        tau_j(t) - tau_j(t-1)                      (what hold-last misses)
- interpolate: tau_j(t) - (tau_j(t-1) + tau_j(t+1)) / 2   (what interpolation misses)
from the other joints' torques, the positions and the velocities around t (their changes t-2..t+2, their values at
t) and j's own changes before the gap (and after it, for interpolation). The future steps are given in both views,
so a causal repair has less. Two models: ridge regression and scikit-learn's gradient-boosted trees. Their pooled
RMSE over the baseline's is what a repair of one-step gaps can reach from these signals (a block drop-out's gap is
mostly one step long). Reads ../shared/data/real with python rosbag.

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
MODELS = {
    "ridge": lambda: make_pipeline(StandardScaler(), Ridge(1.0)),
    "boosted trees": lambda: HistGradientBoostingRegressor(max_iter=300, learning_rate=0.05, random_state=0),
}
HEADER = """# How far a one-step gap can be repaired from what a node has

`scripts/real_predictability.py` (written by it). Pooled RMSE of a model's repair of every step of a dropped Franka
joint over the baseline's, each of the five bags held out once and the model fitted on the other four. The model
reads the other joints' torques, the positions and velocities (their changes from t-2 to t+2 and their values at t)
and the joint's own changes before t, and for interpolation after t too. Future steps are given in both rows, so a
causal repair has less. Models: ridge regression (penalty 1 on standardised inputs) and scikit-learn's
HistGradientBoostingRegressor (300 trees, learning rate 0.05). One fit per bag; no seeds.

"""


def load(name):
    q, v, e = [], [], []
    for _, m, _ in rosbag.Bag(str(REAL / f"franka_panda_gpmpc_{name}.bag")).read_messages(
            topics=["/franka_state_controller/joint_states"]):
        q.append(m.position)
        v.append(m.velocity)
        e.append(m.effort)
    return np.array(q), np.array(v), np.array(e)


def features(q, v, e, dropped, j, view):
    """Inputs and target for every step t in [3, n-3) of one bag."""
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


def held_out_ratio(logs, dropped, j, view, make_model):
    """Pooled RMSE of the model's repair over the baseline's, every bag held out once."""
    miss, base = 0.0, 0.0
    for held in BAGS:
        train = [features(*logs[name], dropped, j, view) for name in BAGS if name != held]
        x, y = np.vstack([a for a, _ in train]), np.concatenate([b for _, b in train])
        xt, yt = features(*logs[held], dropped, j, view)
        miss += ((yt - make_model().fit(x, y).predict(xt))**2).sum()
        base += (yt**2).sum()
    return np.sqrt(miss / base)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, help="write the table here as markdown")
    args = parser.parse_args()
    logs = {name: load(name) for name in BAGS}
    rows = ["| dims dropped | joint | baseline | " + " | ".join(MODELS) + " |", "|---|---|---|" + "---|" * len(MODELS)]
    for dropped in DROPPED:
        for j in dropped:
            for view, baseline in (("hold", "hold-last"), ("interpolate", "interpolation")):
                ratios = [held_out_ratio(logs, dropped, j, view, make) for make in MODELS.values()]
                rows.append(f"| {dropped[0]}, {dropped[1]} | panda_joint{j + 1} | {baseline} | " +
                            " | ".join(f"{r:.2f}" for r in ratios) + " |")
                print(rows[-1], flush=True)
    # White measurement noise on a smooth torque makes successive one-step changes correlate at -0.5.
    rows += ["", "Correlation of successive one-step torque changes, per bag (white noise alone gives -0.5):", "",
             "| joint | " + " | ".join(BAGS) + " |", "|---|" + "---|" * len(BAGS)]
    for j in sorted({j for dims in DROPPED for j in dims}):
        changes = [np.diff(logs[name][2][:, j]) for name in BAGS]
        rows.append(f"| panda_joint{j + 1} | " + " | ".join(f"{np.corrcoef(c[1:], c[:-1])[0, 1]:+.2f}"
                                                            for c in changes) + " |")
    print("\n".join(rows[-6:]))
    if args.out:
        args.out.write_text(HEADER + "\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
