#!/usr/bin/env python3
"""stewartd --calibrate-zero against stewart-drive-sim on the user-space bus.

The six simulated drives have zero offsets of their own (the "truth",
[can.drive] zero_offset in the drive simulator's configuration, up to 1.7 mm
from the platform's hard_min); the plant starts at rest on its brakes at the
park pose, and a "fixture" is said to hold it there (--zero-reference
fixture --fixture-pose = the park pose; the reference platform cannot rest
on its lower end stops: no pose has every leg at hard_min). stewartd,
configured with other offsets, must:
  1. refuse while a leg moves (leg 1's encoder drifting at 2 mm/s, a drive
     simulator of its own): "not at rest", exit 1;
  2. without zero_offset configured: print the drives' own offsets (the
     same error on every leg, within 2 um: the brakes already carry the
     weight at the start), exit 0;
  3. with zero_offset = hard_min configured (up to 2.6 mm off): accept it
     with the default 5 mm tolerance, and refuse it with --zero-tolerance 1,
     naming the legs that moved more, exit 1.
Runtime: four stewartd runs (and two drive simulators) of 0.5 s of loop time each (500 Hz: six drives on one bus) in lockstep, about
2 s in all. Exit 0 pass, 1 a check failed.

  zero_calibration_test.py --stewartd BIN --drive-sim BIN --platform TOML --out DIR
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time
import tomllib

TRUTH = [2.4, 2.4012, 2.3995, 2.4017, 2.4003, 2.3991]  # [m] the drives' own zero offsets


def config(platform, bus, zero_offset=None):
    z = "" if zero_offset is None else f"zero_offset = [{', '.join(repr(x) for x in zero_offset)}]\n"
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
{z}"""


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
    with open(platform, "rb") as f:
        park = tomllib.load(f)["platform"]["poses"]["park"]
    hard_min = 2.4
    bus = os.path.join(a.out, "bus")
    sim_cfg = os.path.join(a.out, "drive-sim.toml")
    with open(sim_cfg, "w") as f:
        f.write(config(platform, bus, TRUTH))
    failures = []
    sim_txt = os.path.join(a.out, "drive-sim.txt")
    sim_log = open(sim_txt, "w")

    def start_sim(extra):
        """The drive simulator (its log appended to drive-sim.txt), once it is ready."""
        sim_log.write(f"=== stewart-drive-sim {' '.join(extra)}\n")
        sim_log.flush()
        ready = open(sim_txt).read().count("ready:") + 1
        p = subprocess.Popen([a.drive_sim, "--config", sim_cfg, "--start-pose", "park", "--exit-after-idle", "30"] + extra,
                             stdout=sim_log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 30
        while open(sim_txt).read().count("ready:") < ready:
            if p.poll() is not None or time.monotonic() > deadline:
                print(open(sim_txt).read())
                p.kill()
                return None
            time.sleep(0.05)
        return p

    def stop_sim(p):
        p.terminate()
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()

    def calibrate(name, zero_offset, extra):
        cfg = os.path.join(a.out, name + ".toml")
        with open(cfg, "w") as f:
            f.write(config(platform, bus, zero_offset))
        cmd = [a.stewartd, "--config", cfg, "--calibrate-zero", "--speed", "max", "--zero-reference", "fixture",
               "--fixture-pose", ",".join(repr(x) for x in park)] + extra
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
        print(f"=== {name}: exit {r.returncode}\n{r.stdout}{r.stderr[-1500:]}")
        m = re.search(r"^zero_offset = \[([^\]]*)\]", r.stdout, flags=re.M)
        offsets = [float(x) for x in m.group(1).split(",")] if m else None
        return r, offsets

    # First a platform that is not at rest: leg 1's encoder runs off at
    # 2 mm/s (the drive simulator's drift knob) from the start.
    sim = start_sim(["--fault", "drift@0:1:0.002"])
    if sim is None:
        return 1
    try:
        r, z = calibrate("moving", None, [])
        if r.returncode != 1 or "is not at rest" not in r.stderr:
            failures.append(f"a leg moving at 2 mm/s: exit {r.returncode}, expected 1 and 'is not at rest'")
    finally:
        stop_sim(sim)
    sim = start_sim([])
    if sim is None:
        return 1
    try:
        r, z = calibrate("first", None, [])
        if r.returncode != 0 or z is None:
            failures.append(f"first calibration: exit {r.returncode}, offsets {z}")
        else:
            # The plant rests at the fixture pose on its brakes (which carry
            # its weight from the start): the offsets are the drives' own.
            d = [x - t for x, t in zip(z, TRUTH)]
            spread = max(d) - min(d)
            print(f"first calibration: offset - the drive's own = {d[0] * 1e3:.4f} mm on leg 1, spread over the legs {spread * 1e6:.2f} um")
            if spread > 2e-6 or abs(d[0]) > 2e-6:
                failures.append(f"first calibration: offsets {z} are not the drives' {TRUTH} "
                                f"(leg 1 {d[0] * 1e6:.2f} um off, spread {spread * 1e6:.2f} um; at most 2 um)")
        r, z = calibrate("accepted", [hard_min] * 6, [])
        if r.returncode != 0:
            failures.append(f"a 1.7 mm change with the 5 mm tolerance: exit {r.returncode}, expected 0")
        r, z = calibrate("refused", [hard_min] * 6, ["--zero-tolerance", "1"])
        if r.returncode != 1:
            failures.append(f"a 1.7 mm change with a 1 mm tolerance: exit {r.returncode}, expected 1")
        for leg in (2, 4):  # 1.2 and 1.7 mm off, plus the sag
            if f"leg {leg}: the offset moves" not in r.stderr:
                failures.append(f"the refusal does not name leg {leg}")
        if "leg 6: the offset moves" in r.stderr:
            failures.append("the refusal names leg 6, whose offset moved less than 1 mm")
    finally:
        stop_sim(sim)
        sim_log.close()
    text = open(sim_txt).read()
    if "EMCY" in text and "0 EMCYs" not in text:
        failures.append("the drive simulator sent EMCYs")
    for f in failures:
        print("FAIL: " + f)
    print("zero calibration: " + ("ok" if not failures else f"{len(failures)} check(s) failed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
