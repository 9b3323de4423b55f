#!/usr/bin/env python3
"""scripts/pick_policies.py on a fake medium run made of the committed hopper policies: --keep-expert leaves the
expert (file, selection entry, curve) alone, scores every in-range snapshot with --medium-episodes stochastic
episodes, picks the nearest, checks it on its dataset, records candidates / rescore / dataset, and fails with
one line when no candidate's dataset is within --tolerance; --keep-expert and --keep-medium exclude each other."""
import csv
import json
import pathlib
import shutil
import subprocess
import sys

from check_lib import Checklist, parse_arguments

ROOT = pathlib.Path(__file__).resolve().parent.parent
check = Checklist()


def main():
    args = parse_arguments()
    work = pathlib.Path(args.work)
    run = work / "runs" / "sac-hopper-t"
    (run / "snapshots").mkdir(parents=True)
    policies = work / "policies"
    policies.mkdir()
    shutil.copyfile(ROOT / "policies" / "hopper-expert.h5", policies / "hopper-expert.h5")
    selection = json.load(open(ROOT / "policies" / "selection.json"))
    json.dump({"hopper": {"run": "runs/sac-hopper-s0", "expert": selection["hopper"]["expert"]}},
              open(policies / "selection.json", "w"))
    # A curve whose training scores put 10k and 20k in the medium window (44 +- 15) and 30k out of it; the
    # in-range snapshots are the committed medium and expert actors, so the medium must be the 10k one.
    header = ["step", "eval_return_mean", "eval_normalized_mean"]
    rows = [(10000, 1400.0, 43.0), (20000, 1700.0, 52.0), (30000, 3000.0, 92.0)]
    with open(run / "curve.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        writer.writerows(rows)
    for step, source in ((10000, "hopper-medium.h5"), (20000, "hopper-expert.h5"), (30000, "hopper-expert.h5")):
        shutil.copyfile(ROOT / "policies" / source, run / "snapshots" / f"actor_{step:09d}.h5")
    script = [sys.executable, str(ROOT / "scripts" / "pick_policies.py"), "--runs", str(work / "runs"), "--bin",
              args.bin, "--policies", str(policies), "--envs", "hopper", "--run-name", "sac-{env}-t"]
    pick = script + ["--keep-expert", "--medium-episodes", "5", "--dataset-dir", str(work / "data"),
                     "--dataset-size", "3000", "--tolerance", "100"]
    result = subprocess.run(pick, capture_output=True, text=True)
    check(result.returncode == 0, "pick_policies --keep-expert runs" + ("" if result.returncode == 0 else
                                                                        ": " + result.stderr[-500:]))
    picked = json.load(open(policies / "selection.json"))["hopper"]
    medium = picked["medium"]
    check(picked["expert"] == selection["hopper"]["expert"] and picked["run"] == "runs/sac-hopper-s0",
          "the expert entry is kept")
    check(open(policies / "hopper-expert.h5", "rb").read() == open(ROOT / "policies" / "hopper-expert.h5",
                                                                    "rb").read(), "hopper-expert.h5 is kept")
    check(not (policies / "curves" / "hopper.csv").exists() and (policies / "curves" / "hopper-medium.csv").exists(),
          "the medium run's curve goes to curves/hopper-medium.csv, curves/hopper.csv is untouched")
    check([c["step"] for c in medium.get("candidates", [])] == [10000, 20000],
          "the in-range snapshots (10k, 20k) are the candidates")
    check(medium.get("step") == 10000, f"the candidate nearest the target is picked (got {medium.get('step')})")
    check(medium.get("rescore", {}).get("episodes") == 5, "the pick's rescore has --medium-episodes episodes")
    check(medium.get("dataset", {}).get("rows") == 3000 and "normalized_mean" in medium.get("dataset", {}),
          "the pick's dataset score is recorded")
    check(medium.get("run", "").endswith("sac-hopper-t") and medium.get("steps_trained") == 30000,
          "the medium entry names its run")
    check(open(policies / "hopper-medium.h5", "rb").read() == open(ROOT / "policies" / "hopper-medium.h5",
                                                                    "rb").read(), "hopper-medium.h5 is the pick")

    result = subprocess.run(pick[:-1] + ["0"] + ["--tries", "2"], capture_output=True, text=True)
    message = result.stderr.strip().splitlines()[-1] if result.stderr.strip() else ""
    check(result.returncode != 0 and "no medium candidate's dataset is within 0" in message,
          f"no dataset within --tolerance: a one-line error ({message})")
    result = subprocess.run(script + ["--keep-expert", "--keep-medium"], capture_output=True, text=True)
    check(result.returncode != 0 and "not allowed with" in result.stderr, "--keep-expert excludes --keep-medium")

    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
