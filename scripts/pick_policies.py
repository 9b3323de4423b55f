#!/usr/bin/python3
"""Copies the D4RL-style behaviour policies out of SAC runs into policies/:

    scripts/pick_policies.py --runs runs --bin build/bin [--envs halfcheetah hopper walker2d]

For each env's run (RUNS/sac-<env>-s0):
- expert: the training-time evaluations are single 10-episode scores, and a lucky one is common early
  in SAC, so the --candidates best snapshots by that score are re-scored with evaluate_policy
  (10 episodes, seed 0, stochastic: datasets are rolled out with the stochastic policy, as D4RL's
  were) and the best of them becomes policies/<env>-expert.h5;
- medium: D4RL's medium policies reached "approximately 1/3 the performance of the expert", and their
  datasets score about 40 / 44 / 62 normalised on halfcheetah / hopper / walker2d; the --candidates
  earlier snapshots whose training score is nearest that dataset score (or one third of the expert's
  return, with --medium third) are re-scored stochastically and the nearest becomes policies/<env>-medium.h5
  (--keep-medium leaves it: a run trained further picks a new expert without changing the medium data);
Both are re-scored deterministic and stochastic, the run's curve.csv is copied to
policies/curves/<env>.csv, its checkpoint.h5 (networks + optimisers, no replay buffer) to
policies/checkpoints/<env>.h5, and policies/selection.json records what was picked and the scores."""
import argparse
import csv
import json
import os
import shutil
import subprocess
import tempfile

# Mean normalised episode score of D4RL's *-medium-v2 datasets (what their medium policies achieved).
D4RL_MEDIUM_SCORE = {"halfcheetah": 40.0, "hopper": 44.0, "walker2d": 62.0}


def read_curve(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def snapshot_path(run, row):
    return os.path.join(run, "snapshots", f"actor_{int(row['step']):09d}.h5")


def score(bin_dir, env, policy, stochastic):
    with tempfile.TemporaryDirectory() as work:
        command = [os.path.join(bin_dir, "evaluate_policy"), "--env", env, "--policy", policy, "--episodes", "10",
                   "--seed", "0", "--json", os.path.join(work, "eval.json")]
        if stochastic:
            command.append("--stochastic")
        subprocess.run(command, check=True, capture_output=True, text=True)
        result = json.load(open(os.path.join(work, "eval.json")))
    return {"return_mean": result["mean_return"], "return_std": result["std_return"],
            "normalized_mean": result["mean_normalized"], "normalized_std": result["std_normalized"]}


def pick_medium(args, env, run, snapshots, expert, rescored):
    """The medium snapshot: of those before the expert nearest the target by training score, the one whose
    stochastic re-score is nearest. The target is a dataset score, and datasets are rolled out
    stochastically: a snapshot can score 61 deterministic yet 38 stochastic."""
    earlier = [row for row in snapshots if row["step"] < expert["step"]] or [expert]
    if args.medium == "d4rl" and expert["eval_normalized_mean"] > D4RL_MEDIUM_SCORE[env]:
        key, target = "normalized_mean", D4RL_MEDIUM_SCORE[env]
    else:
        key, target = "return_mean", rescored[int(expert["step"])]["return_mean"] / 3.0
    column = "eval_" + key
    nearest = sorted(earlier, key=lambda row: abs(row[column] - target))[:args.candidates]
    medium_scores = {int(row["step"]): score(args.bin, env, snapshot_path(run, row), True) for row in nearest}
    return min(nearest, key=lambda row: abs(medium_scores[int(row["step"])][key] - target))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", required=True)
    parser.add_argument("--bin", required=True)
    parser.add_argument("--policies", default=os.path.join(os.path.dirname(__file__), "..", "policies"))
    parser.add_argument("--envs", nargs="+", default=["halfcheetah", "hopper", "walker2d"])
    parser.add_argument("--candidates", type=int, default=5, help="snapshots re-scored for the expert")
    parser.add_argument("--medium", choices=["d4rl", "third"], default="d4rl",
                        help="medium = nearest D4RL's medium dataset score, or one third of the expert return")
    parser.add_argument("--keep-medium", action="store_true",
                        help="pick the expert only; <env>-medium.h5 and its selection entry stay as they are "
                             "(when datasets and runs were already made from it)")
    args = parser.parse_args()
    os.makedirs(os.path.join(args.policies, "curves"), exist_ok=True)
    os.makedirs(os.path.join(args.policies, "checkpoints"), exist_ok=True)
    selection_path = os.path.join(args.policies, "selection.json")
    selection = json.load(open(selection_path)) if os.path.exists(selection_path) else {}
    for env in args.envs:
        run = os.path.join(args.runs, f"sac-{env}-s0")
        curve = read_curve(os.path.join(run, "curve.csv"))
        snapshots = [row for row in curve if os.path.exists(snapshot_path(run, row))]
        candidates = sorted(snapshots, key=lambda row: row["eval_return_mean"])[-args.candidates:]
        rescored = {int(row["step"]): score(args.bin, env, snapshot_path(run, row), True) for row in candidates}
        expert = max(candidates, key=lambda row: rescored[int(row["step"])]["return_mean"])
        entry = {"run": run, "steps_trained": int(curve[-1]["step"]), "curve_rows": len(curve)}
        picks = [("expert", expert)]
        if args.keep_medium:
            if "medium" not in selection.get(env, {}):
                raise SystemExit(f"pick_policies: error: --keep-medium: {selection_path} has no {env} medium")
            entry["medium"] = selection[env]["medium"]
        else:
            picks.append(("medium", pick_medium(args, env, run, snapshots, expert, rescored)))
        for quality, row in picks:
            source = snapshot_path(run, row)
            destination = os.path.join(args.policies, f"{env}-{quality}.h5")
            shutil.copyfile(source, destination)
            entry[quality] = {"step": int(row["step"]), "training_eval_return": row["eval_return_mean"],
                              "training_eval_normalized": row["eval_normalized_mean"],
                              "deterministic": score(args.bin, env, destination, False),
                              "stochastic": score(args.bin, env, destination, True)}
        shutil.copyfile(os.path.join(run, "curve.csv"), os.path.join(args.policies, "curves", f"{env}.csv"))
        shutil.copyfile(os.path.join(run, "checkpoint.h5"), os.path.join(args.policies, "checkpoints", f"{env}.h5"))
        selection[env] = entry
        expert_entry, medium_entry = entry["expert"], entry["medium"]
        print(f"{env}: trained {entry['steps_trained']} steps; expert = step {expert_entry['step']} "
              f"(det {expert_entry['deterministic']['normalized_mean']:.1f}, "
              f"stoch {expert_entry['stochastic']['normalized_mean']:.1f}); medium = step {medium_entry['step']} "
              f"(det {medium_entry['deterministic']['normalized_mean']:.1f}, "
              f"stoch {medium_entry['stochastic']['normalized_mean']:.1f})"
              + (", kept" if args.keep_medium else ""))
    with open(selection_path + ".tmp", "w") as f:
        json.dump(selection, f, indent=2)
        f.write("\n")
    os.replace(selection_path + ".tmp", selection_path)


if __name__ == "__main__":
    main()
