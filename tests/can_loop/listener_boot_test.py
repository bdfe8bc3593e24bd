#!/usr/bin/env python3
"""stewartd boots and runs while `stewart-can dump` listens on the bus.

A listener must not change what the others receive. On the user-space bus
it did: a dump that did not keep up filled its receive queue, the bus
refused (kBusy) frames the others had already got, and the drive
simulator's retries repeated them to stewartd (SDO segments twice: "segment
toggle bit not alternated", "unexpected answer to segment 0"; TPDOs twice:
feedback-stale). Here stewart-drive-sim serves firmware/config/
stewartd-can-udp.toml's two buses (buses moved into --out); on bus 0 one dump
is stopped (SIGSTOP: a listener that reads nothing at all) and one reads;
then stewartd boots and runs tests/can_loop/neutral_sine.csv --boots times.
Each run must exit 0 with six drives booted, stewartd must receive as many
frames on bus 0 as on bus 1 (the same traffic per SYNC: a repeat shows as a
surplus on bus 0; the old bus gave thousands), and the drive simulator must
have had no send refused. About 1.5 s per boot.

  listener_boot_test.py --stewartd BIN --drive-sim BIN --stewart-can BIN
                        --base-config TOML --trajectory CSV --out DIR [--boots N]
Exit 0 pass, 1 a check failed.
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from udp_config import on_udp_buses  # noqa: E402


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--drive-sim", required=True)
    ap.add_argument("--stewart-can", required=True)
    ap.add_argument("--base-config", required=True)
    ap.add_argument("--trajectory", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--boots", type=int, default=3)
    a = ap.parse_args(argv)
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    base = os.path.abspath(a.base_config)
    text, buses = on_udp_buses(base, a.out)
    if text is None:
        print(f"FAIL: {base}: no [can] buses line to move into {a.out}")
        return 1
    cfg = os.path.join(a.out, "stewartd.toml")
    with open(cfg, "w") as f:
        f.write(text)

    failures = []
    procs = []
    sim_path = os.path.join(a.out, "drive-sim.txt")
    sim_log = open(sim_path, "w")
    sim = subprocess.Popen([a.drive_sim, "--config", cfg, "--exit-after-idle", "30"], stdout=sim_log, stderr=subprocess.STDOUT)
    procs.append(sim)
    try:
        # A bound for a hung start, not a timing claim.
        deadline = time.monotonic() + 30
        while "ready:" not in open(sim_path).read():
            if sim.poll() is not None or time.monotonic() > deadline:
                print(open(sim_path).read())
                return 1
            time.sleep(0.05)

        def sockets():
            return len([n for n in os.listdir(buses[0]) if n.endswith(".sock")])

        def dump(name):
            before = sockets()
            p = subprocess.Popen([a.stewart_can, "dump", "udp:" + buses[0]], stdout=open(os.path.join(a.out, name), "w"),
                                 stderr=subprocess.STDOUT)
            procs.append(p)
            deadline = time.monotonic() + 30
            while sockets() == before and p.poll() is None and time.monotonic() < deadline:
                time.sleep(0.01)  # until it is on the bus
            return p

        stopped = dump("dump-stopped.txt")
        stopped.send_signal(signal.SIGSTOP)
        dump("dump.txt")

        for k in range(1, a.boots + 1):
            r = subprocess.run([a.stewartd, "--config", cfg, "--trajectory", os.path.abspath(a.trajectory), "--duration", "0.3"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
            with open(os.path.join(a.out, f"stewartd-{k}.txt"), "w") as f:
                f.write(r.stdout + r.stderr)
            counts = dict(re.findall(r"udp:\S*/(bus\d): sent \d+, received (\d+)", r.stderr))
            print(f"=== boot {k}: exit {r.returncode}, received bus0 {counts.get('bus0')} bus1 {counts.get('bus1')}")
            if r.returncode != 0 or "6 drives booted" not in r.stderr:
                why = re.findall(r"^stewartd: (?:can: leg \d.*(?:SDO|cannot|no )|FAULT ).*$", r.stderr, flags=re.M)
                failures.append(f"boot {k}: exit {r.returncode}: " + (why[0] if why else r.stderr.strip()[-300:]))
                continue
            r0, r1 = int(counts.get("bus0", -1)), int(counts.get("bus1", -1))
            # Heartbeats at the very end may fall either side of the exit.
            if r1 <= 0 or abs(r0 - r1) > 10 + r1 // 100:
                failures.append(f"boot {k}: stewartd received {r0} frames on bus 0 (the listeners' bus) and {r1} on bus 1")
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGCONT)
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        sim_log.close()
    heard = open(os.path.join(a.out, "dump.txt")).read().count(" bus0 583#")
    if heard == 0:
        failures.append("the dump that reads printed none of node 3's SDO answers")
    text = open(sim_path).read()
    m = re.search(r"\((\d+) send retries", text)
    print(text.strip().splitlines()[-1] if text.strip() else "(no drive simulator output)")
    if not m or m.group(1) != "0":
        failures.append(f"the drive simulator had sends refused and retried: {m.group(1) if m else 'no summary'}")
    for f in failures:
        print("FAIL: " + f)
    print("listener boots: " + ("ok" if not failures else f"{len(failures)} check(s) failed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
