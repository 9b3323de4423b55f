"""Cross-check: corimp's MICE and KNN imputers give scikit-learn's answers (within 1e-4).

The same float32 actions and masks go to scikit-learn (float64, NaN where the mask is 0) and to
imputer_check_runner. Scenarios: the paper's protocol (c dims chosen once, each row masked on them
with probability p), independent per-entry masking, fit on one set and impute another (transform
semantics), and a model saved and reloaded in between.

KNN: on block masks the reference is KNNImputer() with its default arguments: every donor of a missing
column is then a complete row, so no distance is NaN. scikit-learn 1.2 still averages donors with NaN
distance (no shared coordinate) when fewer than k finite-distance donors exist; corimp follows the 1.6
rule (#29135) that they never count. With independent masking the reference therefore uses a weights
callable giving NaN distances weight 0, which is that rule; check_knn_nan_donors.py shows where the two
differ.
"""
import os
import sys
import warnings

import h5py
import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.experimental import enable_iterative_imputer  # noqa: F401
from sklearn.impute import IterativeImputer, KNNImputer

from check_lib import Checklist, argument_parser, parse_arguments, run

TOLERANCE = 1e-4


def correlated_actions(rng, rows, dims):
    """Actions in [-1, 1] driven by 3 latent factors, like a locomotion policy's efforts."""
    latent = rng.standard_normal((rows, 3))
    mixing = rng.standard_normal((3, dims))
    return np.tanh(0.6 * latent @ mixing + 0.2 * rng.standard_normal((rows, dims))).astype(np.float32)


def block_mask(rng, rows, dims, missing_dims, rate):
    """Paper protocol: `missing_dims` columns chosen once; each row loses all of them with prob `rate`."""
    chosen = rng.choice(dims, size=missing_dims, replace=False)
    mask = np.ones((rows, dims), dtype=np.uint8)
    dropped = rng.random(rows) < rate
    mask[np.ix_(dropped, chosen)] = 0
    return mask


def entry_mask(rng, rows, dims, rate):
    """Independent per-entry masking; every column keeps at least one observed value."""
    mask = (rng.random((rows, dims)) >= rate).astype(np.uint8)
    mask[0] = 1
    return mask


def with_nan(actions, mask):
    values = actions.astype(np.float64)
    values[mask == 0] = np.nan
    return values


def knn_without_nan_donors(distances):
    return np.where(np.isnan(distances), 0.0, 1.0)


def sklearn_reference(method, fit_actions, fit_mask, actions, mask, block):
    fit_x = with_nan(fit_actions, fit_mask)
    x = with_nan(actions, mask)
    same = fit_actions is actions and fit_mask is mask
    if method == "mice":
        imputer = IterativeImputer(max_iter=10, tol=1e-3)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            result = imputer.fit_transform(fit_x) if same else imputer.fit(fit_x).transform(x)
        return result, imputer.n_iter_
    default = KNNImputer().fit(fit_x).transform(x)
    if block:
        return default, "reference=KNNImputer()"
    fixed = KNNImputer(n_neighbors=5, weights=knn_without_nan_donors).fit(fit_x).transform(x)
    return fixed, f"reference=NaN-weight-0, KNNImputer()-differs-at={int((np.abs(fixed - default) > TOLERANCE).sum())}"


def run_corimp(args, method, name, fit_actions, fit_mask, actions, mask, reload):
    input_path = os.path.join(args.work, f"{name}_{method}_in.h5")
    output_path = os.path.join(args.work, f"{name}_{method}_out.h5")
    with h5py.File(input_path, "w") as f:
        f["fit_actions"] = fit_actions
        f["fit_mask"] = fit_mask
        f["actions"] = actions
        f["mask"] = mask
    command = [os.path.join(args.bin, "imputer_check_runner"), "--method", method,
               "--input", input_path, "--output", output_path]
    if reload:
        command += ["--reload-via", os.path.join(args.work, f"{name}_{method}_model.h5")]
    run(command)
    with h5py.File(output_path, "r") as f:
        rounds = int(f.attrs["rounds"]) if "rounds" in f.attrs else None
        return f["imputed"][()], rounds


def compare(check, args, name, fit_actions, fit_mask, actions=None, mask=None, reload=False, block=False):
    """`block`: every mask is a block mask, so KNN is compared with KNNImputer() as it comes."""
    if actions is None:
        actions, mask = fit_actions, fit_mask
    for method in ("mice", "knn"):
        expected, sklearn_note = sklearn_reference(method, fit_actions, fit_mask, actions, mask, block)
        got, rounds = run_corimp(args, method, name, fit_actions, fit_mask, actions, mask, reload)
        diff = float(np.max(np.abs(got.astype(np.float64) - expected)))
        observed_exact = bool(np.array_equal(got[mask == 1], actions[mask == 1]))
        detail = f"rounds={rounds} sklearn_rounds={sklearn_note}" if method == "mice" else sklearn_note
        check(diff < TOLERANCE and observed_exact and (method == "knn" or rounds == sklearn_note),
              f"{name:28s} {method:4s} rows={actions.shape[0]:5d} missing={int((mask == 0).sum()):5d} "
              f"max|diff|={diff:.2e} observed_exact={observed_exact} {detail}")


def main():
    args = parse_arguments(argument_parser(__doc__))
    rng = np.random.default_rng(20240)

    check = Checklist()
    actions = correlated_actions(rng, 800, 6)
    compare(check, args, "paper_block_c2_p0.5", actions, block_mask(rng, 800, 6, 2, 0.5), block=True)
    actions = correlated_actions(rng, 600, 6)
    compare(check, args, "paper_block_c3_p0.3", actions, block_mask(rng, 600, 6, 3, 0.3), block=True)
    actions = correlated_actions(rng, 500, 6)
    compare(check, args, "entry_p0.3", actions, entry_mask(rng, 500, 6, 0.3))

    actions = correlated_actions(rng, 400, 3)
    compare(check, args, "entry_p0.5_3dims", actions, entry_mask(rng, 400, 3, 0.5))
    # Few rows, many holes: some receivers have fewer than k finite-distance donors (the #29135 case).
    actions = correlated_actions(rng, 12, 3)
    compare(check, args, "entry_p0.6_12rows", actions, entry_mask(rng, 12, 3, 0.6))

    fit_actions = correlated_actions(rng, 700, 6)
    fit_mask = block_mask(rng, 700, 6, 2, 0.5)
    new_actions = correlated_actions(rng, 300, 6)
    compare(check, args, "transform_block_to_entry", fit_actions, fit_mask,
            new_actions, entry_mask(rng, 300, 6, 0.25), reload=False)
    compare(check, args, "transform_reloaded_model", fit_actions, fit_mask,
            new_actions, block_mask(rng, 300, 6, 2, 0.5), reload=True, block=True)
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
