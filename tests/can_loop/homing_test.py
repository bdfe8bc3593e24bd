#!/usr/bin/env python3
"""stewartd --home against stewart-drive-sim on the user-space bus.

The six simulated drives have incremental encoders (they count from 0
wherever the leg is at power-on) and home switches that turn on 29 mm above
the park leg length (3.06 m; park is 3.0309 m). Against one drive simulator
process, in order:
  1. a scripted run before homing: the lengths the drives report make no
     pose; refused at once (FAULT forward-kinematics, exit 1), nothing moves;
  2. stewartd --home (method 19): the six legs rise together at 10 mm/s
     until each drive finds its switch; exit 0, every leg "homed at 3.0600 m"
     after 29-31 mm, and the plant (the simulator's truth log) moved the legs
     together, never more than homing_spread apart, at most homing_force each;
  3. the scripted paper run on the homed drives: it tracks (exit 0, max|dq|
     below 8 mm at 500 Hz on one bus: 6.08 mm measured, the same as with
     absolute encoders);
and against a second simulator whose leg 3 is seized (held by its brake):
  4. stewartd --home stops every drive (quick stop) as soon as leg 3 lags,
     names it, exit 1; no leg travelled more than 12 mm (3.9 mm measured), leg 3 at
     most 2 mm (its brake's give).
Runtime: about 10 s (500 Hz, lockstep). Exit 0 pass, 1 a check failed.

  homing_test.py --stewartd BIN --drive-sim BIN --platform TOML --out DIR
"""
import argparse
import csv
import os
import re
import shutil
import subprocess
import sys
import time

HOME = 3.06      # [m] the switches' edge, = home_length
PARK = 3.0309    # [m] the reference platform's park leg length
SPREAD = 0.01    # [m] homing_spread


def config(platform, bus):
    return f"""platform_file = "{platform}"
[backend]
type = "can"
[loop]
rate_hz = 500
[can]
buses = "udp:{bus}"
lockstep = true
lockstep_timeout = 1.0
sdo_timeout = 0.2
boot_timeout = 5.0
[can.drive]
homing_method = 19
home_length = {HOME}
homing_speed = 0.01
homing_spread = {SPREAD}
"""


def start_sim(a, name, cfg, extra):
    out = os.path.join(a.out, name + ".txt")
    log = open(out, "w")
    truth = os.path.join(a.out, name + "-truth.csv")
    p = subprocess.Popen([a.drive_sim, "--config", cfg, "--encoder", "incremental", "--home-switch", str(HOME), "--log", truth,
                          "--exit-after-idle", "30"] + extra, stdout=log, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 30
    while "ready:" not in open(out).read():
        if p.poll() is not None or time.monotonic() > deadline:
            print(open(out).read())
            raise RuntimeError(f"{name}: stewart-drive-sim did not start")
        time.sleep(0.05)
    return p, log, truth


def stop_sim(p, log):
    p.terminate()
    try:
        p.wait(timeout=10)
    except subprocess.TimeoutExpired:
        p.kill()
    log.close()


def run(a, name, cfg, args):
    cmd = [a.stewartd, "--config", cfg, "--speed", "max"] + args
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
    text = "\n".join(l for l in r.stderr.splitlines() if "can: leg" not in l)
    print(f"=== {name}: {' '.join(args)}: exit {r.returncode}\n{r.stdout}{text[-1500:]}")
    return r


def truth_legs(path):
    """The simulator's truth log (read once it exited): one row per SYNC cycle, leg lengths l1..l6."""
    with open(path) as f:
        return [[float(row[f"l{i}"]) for i in range(1, 7)] for row in csv.DictReader(f) if row.get("l6")]


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--drive-sim", required=True)
    ap.add_argument("--platform", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    platform = os.path.abspath(a.platform)
    failures = []

    bus = os.path.join(a.out, "bus")
    cfg = os.path.join(a.out, "stewartd.toml")
    with open(cfg, "w") as f:
        f.write(config(platform, bus))
    sim, log, truth = start_sim(a, "drive-sim", cfg, [])
    try:
        r = run(a, "unhomed", cfg, ["--trajectory", "paper", "--no-status"])
        if r.returncode != 1 or "FAULT forward-kinematics" not in r.stderr:
            failures.append(f"1. a run before homing: exit {r.returncode}, expected 1 with FAULT forward-kinematics")
        if "homing_method = 19" not in r.stderr:
            failures.append("1. the start does not say the drives must be homed (NOTE homing_method)")

        r = run(a, "home", cfg, ["--home"])
        homed = re.findall(r"^leg (\d): homed at ([0-9.]+) m after \+([0-9.]+) mm", r.stdout, flags=re.M)
        if r.returncode != 0 or len(homed) != 6:
            failures.append(f"2. stewartd --home: exit {r.returncode}, {len(homed)} legs homed, expected 0 and 6")
        for leg, at, mm in homed:
            if abs(float(at) - HOME) > 1e-4 or not 29.0 <= float(mm) <= 31.0:
                failures.append(f"2. leg {leg} homed at {at} m after {mm} mm, expected {HOME} m after ~29 mm")
        r = run(a, "homed run", cfg, ["--trajectory", "paper", "--no-status"])
        m = re.search(r"max\|dq\| while tracking ([0-9.]+) mm", r.stderr)
        dq = float(m.group(1)) if m else None
        if r.returncode != 0 or dq is None or dq > 8.0:
            failures.append(f"3. the paper run after homing: exit {r.returncode}, max|dq| {dq} mm, expected 0 and < 8 mm")
    finally:
        stop_sim(sim, log)
    # The plant's truth over runs 1 and 2: up to where run 3 lifts the legs
    # off the switches (its engage rises from there to neutral).
    rows = truth_legs(truth)
    end = next((k for k, row in enumerate(rows) if max(row) > HOME + 0.0005), len(rows))
    rows = rows[:end]
    if rows:
        moved = [[x - y for x, y in zip(row, rows[0])] for row in rows]
        spread = max(max(m) - min(m) for m in moved)
        top = [max(m[i] for m in moved) for i in range(6)]
        print(f"1.-2. the plant: from {rows[0][0]:.4f} m every leg rose {min(top) * 1e3:.1f}..{max(top) * 1e3:.1f} mm, at most "
              f"{spread * 1e3:.2f} mm apart")
        if max(abs(x - PARK) for x in rows[0]) > 1e-3:
            failures.append(f"1. the plant did not start at park: {rows[0]}")
        # Each to its switch (from where it sat on its brake, 0.4 mm below park).
        if spread > SPREAD or not all(abs(t - (HOME - rows[0][i])) < 1e-3 for i, t in enumerate(top)):
            failures.append(f"2. the plant's legs rose {top} (expected {HOME - rows[0][0]:.4f} m each), {spread * 1e3:.2f} mm apart")
    else:
        failures.append("2. no truth rows")

    bus2 = os.path.join(a.out, "bus-seized")
    cfg2 = os.path.join(a.out, "stewartd-seized.toml")
    with open(cfg2, "w") as f:
        f.write(config(platform, bus2))
    sim, log, truth = start_sim(a, "drive-sim-seized", cfg2, ["--fault", "seize@0:3"])
    try:
        r = run(a, "seized", cfg2, ["--home"])
        if r.returncode != 1 or "leg 3" not in r.stderr or "every drive was stopped (quick stop)" not in r.stderr:
            failures.append(f"4. homing with leg 3 seized: exit {r.returncode}, expected 1 naming leg 3 and the quick stop")
        rows = truth_legs(truth)
        if rows:
            top = [max(abs(row[i] - rows[0][i]) for row in rows) for i in range(6)]
            print(f"4. the plant: the legs moved at most {', '.join(f'{t * 1e3:.1f}' for t in top)} mm")
            # (leg 3: its brake's give as the load shifts, ~1 mm)
            if max(top) > 0.012 or top[2] > 2e-3:
                failures.append(f"4. with leg 3 seized the legs moved {top} m (at most 12 mm, leg 3 at most 2 mm)")
    finally:
        stop_sim(sim, log)

    for f in failures:
        print("FAIL: " + f)
    print("homing: " + ("ok" if not failures else f"{len(failures)} check(s) failed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
