#!/usr/bin/env python3
"""stewart-washout's manoeuvres through the real program: the CSV of each is
written, and what the occupant feels (the platform's specific force in its
own axes) matches the scaled command once the tilt has caught up with a
sustained part, while the travel stays inside the envelope:
  braking: felt x within 0.05 m/s^2 of -2 (0.5 x -4) at 7-9 s;
  turn:    felt y within 0.05 of 1.5 (0.5 x 3) at 11-14 s, yaw back under 1 deg;
  runway:  felt x within 0.05 of 1.25 at 9-14 s (between the bumps too);
and every travel under 200 mm (the reference platform's soft leg limits are
not reached: the envelope scale stays 1).
With gnuplot installed the figures must exist too.

  washout_figures_test.py --washout BIN --out DIR
"""
import argparse
import csv
import os
import shutil
import subprocess
import sys


def rows(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--washout", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    shutil.rmtree(a.out, ignore_errors=True)
    r = subprocess.run([a.washout, "--out", a.out], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
    print(r.stdout + r.stderr)
    failures = []
    if r.returncode != 0:
        failures.append(f"exit {r.returncode}")
    checks = {"braking": ("fx_felt", "fx_want", 7.0, 9.0), "turn": ("fy_felt", "fy_want", 11.0, 14.0),
              "runway": ("fx_felt", "fx_want", 9.0, 14.0)}
    for name, (felt, want, t0, t1) in checks.items():
        path = os.path.join(a.out, f"washout-{name}.csv")
        if not os.path.exists(path):
            failures.append(f"{name}: no {path}")
            continue
        d = rows(path)
        worst = max(abs(x[felt] - x[want]) for x in d if t0 <= x["t"] <= t1)
        travel = max(max(abs(x["X"]), abs(x["Y"]), abs(x["Z"])) for x in d)
        print(f"{name}: |{felt} - {want}| <= {worst:.3f} m/s^2 over {t0}-{t1} s; travel up to {travel * 1e3:.1f} mm")
        if worst > 0.05:
            failures.append(f"{name}: felt differs from the scaled command by {worst:.3f} m/s^2 over {t0}-{t1} s")
        if travel > 0.2:
            failures.append(f"{name}: travel {travel * 1e3:.1f} mm")
        if name == "turn" and abs(d[-1]["gamma"]) > 0.0175:
            failures.append(f"turn: yaw {d[-1]['gamma']:.4f} rad at the end, not washed out")
        if shutil.which("gnuplot") and not os.path.exists(os.path.join(a.out, f"washout-{name}.png")):
            failures.append(f"{name}: no figure although gnuplot is installed")
    for f in failures:
        print("FAIL: " + f)
    print("washout figures: " + ("ok" if not failures else f"{len(failures)} check(s) failed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
