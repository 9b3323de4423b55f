#!/usr/bin/env python3
"""KNN's one documented departure from the installed scikit-learn, shown entry by entry.

corimp's KNN never counts a donor whose nan_euclidean distance is NaN (it shares no observed dim with the
row), as scikit-learn does since 1.6 (#29135). scikit-learn 1.2, installed here, averages such donors in
when fewer than k finite-distance donors observe the column. On block masks (the paper's protocol) every
donor of a missing column is a complete row, so no distance is NaN and both agree (check_mice_knn_sklearn
asserts that against KNNImputer() with its defaults). On entry masks they differ, and exactly where this
script predicts: a missing (row, column) with at least one finite-distance donor, fewer than k of them,
and some NaN-distance donors besides. Everywhere else corimp equals KNNImputer() with its defaults; at
those entries it equals the newer rule (KNNImputer with weights giving NaN distances weight 0)."""
import os
import sys

import h5py
import numpy as np
import sklearn
from sklearn.impute import KNNImputer

from check_lib import Checklist, argument_parser, parse_arguments, tool

TOLERANCE = 1e-5
K = 5


def nan_donor_entries(values):
    """(row, col) pairs where 1 <= finite-distance donors < K and some donor's distance is NaN."""
    observed = ~np.isnan(values)
    entries = set()
    for i, j in zip(*np.nonzero(~observed)):
        donors = np.nonzero(observed[:, j])[0]
        shared = (observed[donors] & observed[i]).any(axis=1)
        finite = int(shared.sum())
        if 1 <= finite < K and finite < donors.size:
            entries.add((int(i), int(j)))
    return entries


def corimp_knn(args, actions, mask):
    path_in = os.path.join(args.work, "nan_donors_in.h5")
    path_out = os.path.join(args.work, "nan_donors_out.h5")
    with h5py.File(path_in, "w") as f:
        f["fit_actions"] = f["actions"] = actions
        f["fit_mask"] = f["mask"] = mask
    tool(args.bin, "imputer_check_runner", "--method", "knn", "--input", path_in, "--output", path_out)
    with h5py.File(path_out, "r") as f:
        return f["imputed"][()].astype(np.float64)


def main():
    args = parse_arguments(argument_parser(__doc__))
    rng = np.random.default_rng(29135)

    # Few rows and many holes, so that some receivers have fewer than k finite-distance donors (and
    # NaN-distance ones besides) while most still have k or more.
    actions = np.tanh(rng.standard_normal((24, 4))).astype(np.float32)
    mask = (rng.random((24, 4)) >= 0.6).astype(np.uint8)
    mask[0] = 1
    values = actions.astype(np.float64)
    values[mask == 0] = np.nan
    observed = mask != 0

    ours = corimp_knn(args, actions, mask)
    default = KNNImputer().fit_transform(values)
    newer = KNNImputer(weights=lambda d: np.where(np.isnan(d), 0.0, 1.0)).fit_transform(values)
    predicted = nan_donor_entries(values)
    differs = {(int(i), int(j)) for i, j in zip(*np.nonzero(np.abs(ours - default) > TOLERANCE))}
    print(f"scikit-learn {sklearn.__version__}: {int((mask == 0).sum())} missing entries, "
          f"{len(predicted)} with NaN-distance donors among fewer than {K} finite ones")
    print(f"corimp differs from KNNImputer() at {len(differs)} entries; max |corimp - newer rule| = "
          f"{float(np.max(np.abs(ours - newer))):.2e}")

    check = Checklist()
    check(float(np.max(np.abs(ours - newer))) <= TOLERANCE, "corimp follows the rule that NaN-distance donors never "
          "count", show=False)
    old_rule = tuple(int(p) for p in sklearn.__version__.split(".")[:2]) < (1, 6)
    expected = predicted if old_rule else set()
    check(differs == expected, f"corimp and KNNImputer() differ at {sorted(differs - expected)} unexpectedly and "
          f"agree at {sorted(expected - differs)} where scikit-learn {sklearn.__version__} should differ", show=False)
    full = sum(int((observed[observed[:, j], :] & observed[i]).any(axis=1).sum()) >= K
               for i, j in zip(*np.nonzero(~observed)))
    print(f"{full} missing entries have at least {K} finite-distance donors")
    check(not (old_rule and len(predicted) < 5) and full >= 10, "the fixture has both kinds of entries",
          show=False)
    return check.exit_code("ok")


if __name__ == "__main__":
    sys.exit(main())
