#!/usr/bin/env python3
"""The report scripts on train_agent runs: summarize_runs.py gives a real run's steps, final score (mean
of the last five evaluations) and training time, sums the segments of a curve whose wall time restarted
at a resume, and names the published score of a *-medium run; plot_learning_curves.py draws a PNG.
A missing run directory is one line on stderr and a non-zero exit."""
import csv
import json
import os

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402

from check_lib import PYTHON, check, parse_arguments, path_in, run  # noqa: E402
from check_offline_train import train, write  # noqa: E402

SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts")


def script(name, *args, expect_ok=True):
    return run([PYTHON, os.path.join(SCRIPTS, name), *args], expect=0 if expect_ok else None)


def write_curve(folder, rows):
    os.makedirs(folder)
    with open(os.path.join(folder, "curve.csv"), "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["step", "wall_seconds", "eval_normalized_mean", "eval_normalized_std"])
        writer.writerows(rows)


def main():
    args = parse_arguments()
    w = path_in(args.work)

    # A real run, stopped and resumed: its wall time keeps counting across the resume.
    data = write(w("hopper.hdf5"))
    real = w("td3bc-hopper-tiny-s3")
    train(args, "td3bc", data, real, 100)
    train(args, "td3bc", data, real, 150, "--resume")
    with open(os.path.join(real, "curve.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    walls = [float(r["wall_seconds"]) for r in rows]
    check(walls == sorted(walls) and walls[0] > 0, f"wall_seconds must grow across the resume: {walls}")

    # Written by an older binary: wall time restarted at the resume after step 20 (10 + 20 + 15 s).
    old = w("iql-walker2d-medium-s0")
    write_curve(old, [[10, 4.0, 50.0, 1.0], [20, 10.0, 60.0, 1.0], [30, 5.0, 70.0, 1.0], [40, 15.0, 65.0, 1.0],
                      [50, 18.0, 40.0, 1.0], [60, 20.0, 45.0, 1.0]])
    script("summarize_runs.py", real, old, "--json", w("summary.json"))
    with open(w("summary.json")) as f:
        lines = json.load(f)
    scores = [float(r["eval_normalized_mean"]) for r in rows]
    check(lines[0]["steps"] == 150 and lines[0]["evaluations"] == 6, lines[0])
    check(abs(lines[0]["final_score"] - sum(scores[-5:]) / 5) < 1e-9, lines[0])
    # The last-five window of train_agent itself (summary.json, from curve.csv's 6 digits), over six
    # evaluations: it must leave the first one out, and the script must give the same number.
    with open(os.path.join(real, "summary.json")) as f:
        cpp = json.load(f)
    check(cpp["evaluations"] == 6 and len(cpp["last_scores"]) == 5, cpp)
    check(np.allclose(cpp["last_scores"], scores[-5:], rtol=1e-5, atol=0), (cpp, scores))
    check(abs(cpp["final_score"] - sum(scores[-5:]) / 5) < 1e-5, (cpp, scores))
    check(abs(sum(scores[-5:]) / 5 - sum(scores) / 6) > 1e-4, f"six scores alike, the window is untested: {scores}")
    check(abs(lines[0]["final_score"] - cpp["final_score"]) < 1e-9, (lines[0], cpp))
    print(f"ok   last five of six evaluations: train_agent {cpp['final_score']:.6f}, "
          f"summarize_runs {lines[0]['final_score']:.6f}, all six {sum(scores) / 6:.6f}")
    check(abs(lines[0]["wall_seconds"] - walls[-1]) < 1e-9 and lines[0]["published"] is None, lines[0])
    check(lines[1] == {"run": "iql-walker2d-medium-s0", "steps": 60, "evaluations": 6,
                       "final_score": (60 + 70 + 65 + 40 + 45) / 5, "best_score": 70.0, "best_step": 30,
                       "wall_seconds": 30.0, "published": 78.3}, lines[1])
    print("ok   summarize_runs:", lines[1])

    script("plot_learning_curves.py", real, old, "--out", w("curves.png"))
    height, width, _ = matplotlib.image.imread(w("curves.png")).shape
    check(height > 100 and width > 100, (height, width))
    print(f"ok   plot_learning_curves: {width}x{height} PNG")

    for name in ("summarize_runs.py", "plot_learning_curves.py"):
        extra = ["--out", w("never.png")] if name.startswith("plot") else []
        result = script(name, w("no-such-run"), *extra, expect_ok=False)
        lines = result.stderr.strip().splitlines()
        check(result.returncode != 0 and len(lines) == 1 and "no such file" in lines[0], (result.returncode, lines))
        print(f"ok   {name} on a missing run: {lines[0]}")
    check(not os.path.exists(w("never.png")), "plot_learning_curves.py wrote a PNG for a missing run")


if __name__ == "__main__":
    main()
