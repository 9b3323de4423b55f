#!/usr/bin/env python3
"""How predictable a Franka torque's one-step change is (docs/results/real/live.md): least squares of
tau_j(t) - tau_j(t-1) on the other joints' changes, the velocity changes at t-2..t+2, the velocities and the
positions, fitted on four bags and scored (R^2) on pih_1 — with future steps included, so a causal repair has
less. sqrt(1 - R^2) bounds the RMSE a repair of one-step gaps can reach against holding the last value.
Reads ../shared/data/real with python rosbag; writes nothing.

  /usr/bin/python3 scripts/real_predictability.py"""
import pathlib

import numpy as np
import rosbag

REAL = pathlib.Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "real"
BAGS = ["pih_1", "pih_2", "pih_3", "pih_back_2", "pih_back_3"]


def load(name):
    q, v, e = [], [], []
    for _, m, _ in rosbag.Bag(str(REAL / f"franka_panda_gpmpc_{name}.bag")).read_messages(
            topics=["/franka_state_controller/joint_states"]):
        q.append(m.position)
        v.append(m.velocity)
        e.append(m.effort)
    return np.array(q), np.array(v), np.array(e)


def features(q, v, e, dropped):
    de, dv = np.diff(e, axis=0), np.diff(v, axis=0)
    n = len(de)
    x = [dv[2 + lag:n - 2 + lag] for lag in (-2, -1, 0, 1, 2)] + [v[2:n - 2], q[2:n - 2],
                                                               np.delete(de[2:n - 2], dropped, axis=1)]
    return np.hstack(x + [np.ones((n - 4, 1))]), de[2:n - 2]


def main():
    logs = {name: load(name) for name in BAGS}
    for dropped in ([0, 1], [1, 3]):
        train = [features(*logs[name], dropped) for name in BAGS[1:]]
        x, y = np.vstack([a for a, _ in train]), np.vstack([b for _, b in train])
        xt, yt = features(*logs["pih_1"], dropped)
        for j in dropped:
            w = np.linalg.solve(x.T @ x + 0.1 * np.eye(x.shape[1]), x.T @ y[:, j])
            r2 = 1 - (yt[:, j] - xt @ w).var() / yt[:, j].var()
            print(f"dims {dropped} dropped, joint {j + 1}: R^2 {r2:.2f} on pih_1, sqrt(1 - R^2) {np.sqrt(1 - r2):.2f}")


if __name__ == "__main__":
    main()
