#!/usr/bin/env python3
"""Lockstep on a loaded machine: the CAN closed loop and the fault-matrix
rows that depend on timing, run while `stress-ng --cpu 2` keeps both cores
busy. In lockstep both sides count time in SYNCs (docs/can-backend.md,
"Time"), so a busy machine may make a run slower in wall-clock time but must
not change what it does: the same rows hold, no heartbeat is judged lost
that was not stopped, the tracking stays inside the same bounds.

  beside_load.py --stewartd BIN --drive-sim BIN --stewartctl BIN --platform TOML --out DIR

Runs, each with its own checks (they are the checks of the idle runs):
  1. the paper trajectory over two user-space buses, lockstep, the velocity
     estimated by the master (closed_loop.py, exit 0, max|dq| <= 3 mm);
  2. the fault matrix's CAN rows for a lost heartbeat, one per state
     (fault_matrix.py --backend can --only heartbeat): judged lost when it
     was stopped, in every state, and at no other time.
Wall time: ~26 s beside stress-ng on two cores (about 15 s idle); the load
ends with the runs (stress-ng --timeout bounds it against a crash of this
script). Exit 0 pass, 1 a run failed, 77 skipped (no stress-ng: Debian
package stress-ng).
"""
import argparse
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--drive-sim", required=True)
    ap.add_argument("--stewartctl", required=True)
    ap.add_argument("--platform", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--cpus", type=int, default=2, help="stress-ng --cpu N")
    a = ap.parse_args(argv)
    stress = shutil.which("stress-ng")
    if stress is None:
        print("SKIP: no stress-ng on PATH (Debian package stress-ng; tools/test installs it)")
        return 77
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    # --timeout: the load cannot outlive a run that hangs (the runs have their own timeouts).
    load = subprocess.Popen([stress, "--cpu", str(a.cpus), "--timeout", "300", "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(0.5)  # the workers are running before the first run starts
    failed = []
    t0 = time.monotonic()
    try:
        bus = os.path.join(a.out, "loop")
        runs = [
            ("closed loop, 2 buses, lockstep", [
                sys.executable, os.path.join(ROOT, "tests", "can_loop", "closed_loop.py"),
                "--stewartd", a.stewartd, "--drive-sim", a.drive_sim, "--platform", a.platform,
                "--out", bus, "--speed", "max", "--max-dq", "3.0",
                "--bus", "udp:" + os.path.join(bus, "bus0"), "--bus", "udp:" + os.path.join(bus, "bus1")]),
        ]
        for only in ("heartbeat",):
            runs.append((f"fault matrix, CAN rows '{only}'", [
                sys.executable, os.path.join(HERE, "fault_matrix.py"),
                "--stewartd", a.stewartd, "--drive-sim", a.drive_sim, "--stewartctl", a.stewartctl,
                "--platform", a.platform, "--out", os.path.join(a.out, "fm"),  # short: the bus sockets live below it
                "--backend", "can", "--only", only, "--jobs", "1"]))
        for name, cmd in runs:
            t = time.monotonic()
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            tail = "\n".join(r.stdout.strip().splitlines()[-8:])
            print(f"=== {name}: exit {r.returncode}, {time.monotonic() - t:.1f} s wall beside stress-ng --cpu {a.cpus}")
            print(tail)
            if r.returncode != 0:
                failed.append(name)
                with open(os.path.join(a.out, name.split(",")[0].replace(" ", "_") + ".txt"), "w") as fp:
                    fp.write(r.stdout)
    finally:
        load.terminate()
        try:
            load.wait(timeout=10)
        except subprocess.TimeoutExpired:
            load.kill()
    print(f"beside load: {len(failed)} of {len(runs)} runs failed, {time.monotonic() - t0:.1f} s wall"
          + ("" if not failed else ": " + "; ".join(failed)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
