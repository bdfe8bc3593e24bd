#!/usr/bin/env python3
"""stewart-qualify on the CAN backend, through real processes: six simulated
CiA 402 drives (stewart-drive-sim, 300 N of Coulomb friction per leg in its
plant) on two user-space buses, and stewart-qualify --quick booting them for
each test, in lockstep (the loop's time is the SYNC count, so a busy machine
slows the run but does not change its figures).

  can_qualify.py --qualify BIN --drive-sim BIN --config-dir DIR --out DIR

Checks:
- refused: a configuration whose buses are real CAN links, without
  --allow-motion (exit 2, saying so; nothing is opened);
- on the rig, with the starting friction_compensation the tool recommends
  for it (the runtime refines it online): no fault, the friction the
  turn-around run identifies within 10 % of the rig's 300 N per leg, the
  friction fed forward by the end of the frequency response between 240 and
  300 N (90 % of the rig's, identified online), every DOF within 10 deg at 1 Hz and above
  8 Hz of bandwidth from the limiter, turn-around within 0.05 g, the report
  naming the CAN drives.

Everything it writes goes to --out (the configurations, each program's
output, the report); the buses live in a short temporary directory (a Unix
socket path holds 107 bytes). Exit 0 when every check held, 1 otherwise.
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

# The rig's friction, and the starting value stewart-qualify recommends for
# it (90 % of the smallest leg's identified 301-302 N), pasted as an operator
# would; the runtime then refines it online (friction_adaptation, on by
# default).
RIG_FRICTION_N = 300.0
COMPENSATION_N = 272.0


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def configs(config_dir, out, buses):
    with open(os.path.join(config_dir, "stewartd-can-udp.toml"), encoding="utf-8") as f:
        base = f.read()
    base = base.replace('platform_file = "platforms/', f'platform_file = "{config_dir}/platforms/')
    base = re.sub(r'^buses = "[^"]*"', f'buses = "{", ".join("udp:" + b for b in buses)}"', base, flags=re.M)
    rig = base + f"\n[sim.friction]\ncoulomb = {RIG_FRICTION_N}\n"
    master = base.replace("\n[can]\n", f"\n[controller]\nfriction_compensation = {COMPENSATION_N}\n\n[can]\n", 1)
    real = re.sub(r'^buses = "[^"]*"', 'buses = "can0, can1"', base, flags=re.M)
    paths = {k: os.path.join(out, k + ".toml") for k in ("rig", "master", "real")}
    write(paths["rig"], rig)
    write(paths["master"], master)
    write(paths["real"], real)
    return paths


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qualify", required=True)
    ap.add_argument("--drive-sim", required=True)
    ap.add_argument("--config-dir", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    bus_dir = tempfile.mkdtemp(prefix="cq-")
    buses = [os.path.join(bus_dir, "bus0"), os.path.join(bus_dir, "bus1")]
    for b in buses:
        os.makedirs(b)
    paths = configs(a.config_dir, a.out, buses)
    failures = []
    rig = None
    try:
        # 1. Real links without --allow-motion: refused before anything opens.
        p = subprocess.run([a.qualify, "--config", paths["real"], "--quick", "--out", os.path.join(a.out, "refused")],
                           capture_output=True, text=True, timeout=60)
        if p.returncode != 2 or "--allow-motion" not in p.stderr or "nothing was enabled" not in p.stderr:
            failures.append(f"real CAN links without --allow-motion: exit {p.returncode}, stderr: {p.stderr.strip()}")
        else:
            print("refused without --allow-motion:", p.stderr.strip())

        # 2. The rig, then the qualification on it.
        rig_log = open(os.path.join(a.out, "drive-sim.txt"), "w")
        rig = subprocess.Popen([a.drive_sim, "--config", paths["rig"]], stdout=rig_log, stderr=subprocess.STDOUT)
        # Its sockets are bound before it prints "ready": 30 s is a start on a
        # machine loaded far beyond what it takes idle (well under 1 s).
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            with open(os.path.join(a.out, "drive-sim.txt"), encoding="utf-8", errors="replace") as f:
                if "ready" in f.read():
                    break
            if rig.poll() is not None:
                break
            time.sleep(0.05)
        else:
            failures.append("stewart-drive-sim did not print 'ready' within 30 s")
        if rig.poll() is not None:
            failures.append(f"stewart-drive-sim exited ({rig.returncode}) before the qualification")
        if not failures:
            start = time.monotonic()
            # Lockstep: about 20 s idle on this machine (160 s of motion); 240 s
            # allows for a machine several times busier.
            p = subprocess.run([a.qualify, "--config", paths["master"], "--quick", "--out", os.path.join(a.out, "report")],
                               capture_output=True, text=True, timeout=240)
            write(os.path.join(a.out, "qualify.txt"), p.stdout + p.stderr)
            print(p.stdout)
            print(f"stewart-qualify on the CAN backend: exit {p.returncode}, {time.monotonic() - start:.1f} s wall")
            if p.returncode != 0:
                failures.append(f"stewart-qualify exit {p.returncode}: {p.stderr.strip()[-2000:]}")
            for dof, above, bw, phase in re.findall(
                    r"^(\S+)\s+-3 dB bandwidth (> )?([0-9.]+) Hz, phase at 1 Hz (-?[0-9.]+) deg", p.stdout, re.M):
                if abs(float(phase)) > 10.0:
                    failures.append(f"{dof}: phase at 1 Hz {phase} deg, beyond 10")
                if float(bw) < 8.0:
                    failures.append(f"{dof}: bandwidth {bw} Hz, below 8")
            if len(re.findall(r"-3 dB bandwidth", p.stdout)) != 6:
                failures.append("not six DOFs in the output")
            m = re.search(r"^friction per leg ([0-9 .-]+) N at", p.stdout, re.M)
            if not m:
                failures.append("no identified friction in the output")
            else:
                for i, v in enumerate(m.group(1).split()):
                    if abs(float(v) - RIG_FRICTION_N) > 0.1 * RIG_FRICTION_N:
                        failures.append(f"leg {i + 1}: identified friction {v} N, the rig's is {RIG_FRICTION_N:.0f} N")
            m = re.search(r"^friction fed forward at the end of the frequency response ([0-9 .-]+) N", p.stdout, re.M)
            if not m:
                failures.append("no friction fed forward in the output")
            else:
                for i, v in enumerate(m.group(1).split()):
                    if not 240.0 <= float(v) <= 300.0:
                        failures.append(f"leg {i + 1}: {v} N of friction fed forward, not in [240, 300]")
            m = re.search(r"^turn-around ([0-9.]+) g", p.stdout, re.M)
            if not m or float(m.group(1)) > 0.05:
                failures.append(f"turn-around: {m.group(1) if m else 'missing'} (goal 0.05 g)")
            report = os.path.join(a.out, "report", "report.md")
            if not os.path.exists(report):
                failures.append(f"no {report}")
            else:
                with open(report, encoding="utf-8") as f:
                    head = f.readline()
                if "CAN drives" not in head:
                    failures.append(f"the report's title does not name the CAN drives: {head.strip()}")
    finally:
        if rig is not None and rig.poll() is None:
            rig.send_signal(signal.SIGTERM)
            try:
                rig.wait(timeout=10)  # it exits at once on SIGTERM; 10 s on a loaded machine
            except subprocess.TimeoutExpired:
                rig.kill()
                failures.append("stewart-drive-sim did not exit within 10 s of SIGTERM")
        shutil.rmtree(bus_dir, ignore_errors=True)
    for f in failures:
        print("FAIL:", f)
    print("can_qualify:", "passed" if not failures else f"{len(failures)} failed")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
