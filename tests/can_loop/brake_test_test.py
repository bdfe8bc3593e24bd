#!/usr/bin/env python3
"""stewartd --brake-test on CAN drives (stewart-drive-sim on the user-space
bus), the bus decoded, and the same test on the sim backend beside it.

The brake test (docs/safety.md, "Brake test") closes every holding brake by
CiA 402 0x60FE ("digital outputs": sub 2 the bit mask, sub 1 bit 0 "set
brake"), enables the drives in cyclic synchronous torque, pushes and pulls
each leg with 1.3 x its static load against its brake, and hands the brakes
back. Checked here, each from what the drives received (a `stewart-can dump`
of the bus) or from the program's own report:
  1. brakes that hold: exit 0, "holds" for every leg, the record says
     "pass"; each leg's travel within 0.1 mm of the sim backend's (one
     HAL contract: the two backends share the drive's mechanics);
  2. on the bus, per node: 0x60FE sub 2 = 1 then sub 1 = 1, each confirmed,
     before its first "enable operation" (controlword 0x000F); sub 1 = 0
     only after its last one; torque only while the brake is set;
  3. leg 3's brake worn (--fault brake-slip@0:3, 0.05 x its capacity):
     exit 1, leg 3 "SLIPS", legs 4..6 not pushed, the record says "fail";
  4. leg 2 without 0x60FE (--fault no-object@0:2:0x60FE): refused naming
     leg 2 and 0x60FE, exit 1, no drive ever enabled, and leg 1's brake,
     set before leg 2 refused, released again.
Runtime: four stewartd runs of ~8 s of loop time in lockstep (500 Hz), about
2 s of wall time each. Each wait has its own bound (30 s for a start).
Exit 0 pass, 1 a check failed.

  brake_test_test.py --stewartd BIN --drive-sim BIN --stewart-can BIN --platform TOML --out DIR
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

ENABLE_OPERATION = 0x000F
SET_BRAKE = 0x60FE


def config(platform, backend, bus, record):
    can = f"""[can]
buses = "udp:{bus}"
lockstep = true
lockstep_timeout = 1.0
sdo_timeout = 0.2
boot_timeout = 5.0
""" if backend == "can" else ""
    return f"""platform_file = "{platform}"
[backend]
type = "{backend}"
[loop]
rate_hz = 500
[safety]
brake_test_record = "{record}"
{can}"""


def parse_report(text):
    """{leg: (push_mm, pull_mm, verdict)} from the report's lines."""
    legs = {}
    for m in re.finditer(r"^leg (\d): load \d+ N; pushing \S+ N moved ([\d.]+) mm, pulling \S+ N moved ([\d.]+) mm: (\w+)",
                         text, flags=re.M):
        legs[int(m.group(1))] = (float(m.group(2)), float(m.group(3)), m.group(4))
    for m in re.finditer(r"^leg (\d): load \d+ N; not tested", text, flags=re.M):
        legs[int(m.group(1))] = (None, None, "not tested")
    return legs


def decode(dump_path):
    """Per node, in the order the master sent them (its frames keep their
    order on the bus; other senders' frames interleave in any order in a
    dump): ('sdo', sub, value) for a 0x60FE download request, ('cw',
    controlword, torque) for an RPDO1; and per node the 0x60FE sub-indices
    the drive confirmed, counted."""
    events = {n: [] for n in range(1, 7)}
    confirmed = {n: {1: 0, 2: 0} for n in range(1, 7)}
    for line in open(dump_path):
        m = re.match(r"\(\d+\.\d+\) \S+ ([0-9A-F]{3})#([0-9A-F]*)", line.strip())
        if not m:
            continue
        cob, data = int(m.group(1), 16), bytes.fromhex(m.group(2))
        if 0x601 <= cob <= 0x606 and len(data) == 8 and (data[0] & 0xE0) == 0x20:
            if int.from_bytes(data[1:3], "little") == SET_BRAKE:
                events[cob - 0x600].append(("sdo", data[3], int.from_bytes(data[4:8], "little")))
        elif 0x581 <= cob <= 0x586 and len(data) == 8 and data[0] == 0x60:
            if int.from_bytes(data[1:3], "little") == SET_BRAKE and data[3] in (1, 2):
                confirmed[cob - 0x580][data[3]] += 1
        elif 0x201 <= cob <= 0x206 and len(data) >= 4:
            events[cob - 0x200].append(("cw", int.from_bytes(data[0:2], "little"),
                                        int.from_bytes(data[2:4], "little", signed=True)))
    return events, confirmed


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--drive-sim", required=True)
    ap.add_argument("--stewart-can", required=True)
    ap.add_argument("--platform", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    platform = os.path.abspath(a.platform)
    bus = os.path.join(a.out, "bus")
    failures = []
    procs = []

    def run_stewartd(name, backend, extra=()):
        record = os.path.join(a.out, name + "-record.toml")
        cfg = os.path.join(a.out, name + ".toml")
        with open(cfg, "w") as f:
            f.write(config(platform, backend, bus, record))
        r = subprocess.run([a.stewartd, "--config", cfg, "--brake-test", "--speed", "max"] + list(extra),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
        with open(os.path.join(a.out, name + ".txt"), "w") as f:
            f.write(r.stdout + r.stderr)
        print(f"=== {name}: exit {r.returncode}\n{r.stdout}{r.stderr[-600:]}")
        rec = open(record).read() if os.path.exists(record) else ""
        return r, rec

    def start_can(name, faults):
        """The drive simulator and a dump of the bus, both once they are on it."""
        sim_txt = os.path.join(a.out, name + "-drive-sim.txt")
        sim_cfg = os.path.join(a.out, name + "-drive-sim.toml")
        with open(sim_cfg, "w") as f:
            f.write(config(platform, "can", bus, ""))
        cmd = [a.drive_sim, "--config", sim_cfg, "--start-pose", "park", "--exit-after-idle", "30"]
        for fault in faults:
            cmd += ["--fault", fault]
        sim = subprocess.Popen(cmd, stdout=open(sim_txt, "w"), stderr=subprocess.STDOUT)
        procs.append(sim)
        deadline = time.monotonic() + 30  # a bound for a hung start, not a timing claim
        while "ready:" not in open(sim_txt).read():
            if sim.poll() is not None or time.monotonic() > deadline:
                print(open(sim_txt).read())
                return None, None
            time.sleep(0.05)
        socks = lambda: len([n for n in os.listdir(bus) if n.endswith(".sock")])
        before = socks()
        dump_path = os.path.join(a.out, name + "-dump.txt")
        dump = subprocess.Popen([a.stewart_can, "dump", "udp:" + bus], stdout=open(dump_path, "w"), stderr=subprocess.STDOUT)
        procs.append(dump)
        while socks() == before and dump.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        return sim, (dump, dump_path)

    def stop_dump(d):
        """Once the dump has printed what it received (it falls behind a
        lockstep run: frames still queued at its SIGTERM would be lost):
        its file quiet for 0.5 s, at most 20 s."""
        p, path = d
        deadline, size, since = time.monotonic() + 20, -1, time.monotonic()
        while time.monotonic() < deadline and time.monotonic() - since < 0.5:
            if os.path.getsize(path) != size:
                size, since = os.path.getsize(path), time.monotonic()
            time.sleep(0.05)
        stop(p)

    def stop(p):
        p.terminate()
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()

    def bus_checks(name, decoded, nodes_enabled):
        events, confirmed = decoded
        for n in range(1, 7):
            ev = events[n]
            sdo = [(i, e[1], e[2]) for i, e in enumerate(ev) if e[0] == "sdo"]
            enabled = [i for i, e in enumerate(ev) if e[0] == "cw" and e[1] == ENABLE_OPERATION]
            if n not in nodes_enabled:
                if enabled:
                    failures.append(f"{name}: node {n} was enabled ({len(enabled)} RPDO1s with controlword 0x000F)")
                continue
            if not enabled:
                failures.append(f"{name}: node {n} never enabled")
                continue
            set_at = [i for i, sub, v in sdo if sub == 1 and v & 1]
            mask_at = [i for i, sub, v in sdo if sub == 2 and v & 1]
            clear_at = [i for i, sub, v in sdo if sub == 1 and not v & 1]
            if not set_at or not mask_at or not mask_at[0] < set_at[0] < enabled[0]:
                failures.append(f"{name}: node {n}: 0x60FE mask then set brake not both before its first enable "
                                f"(mask at {mask_at}, set at {set_at}, first enable at {enabled[0]})")
            writes = {sub: len([1 for _, s, _ in sdo if s == sub]) for sub in (1, 2)}
            if confirmed[n] != writes:
                failures.append(f"{name}: node {n}: 0x60FE writes {writes} by sub-index, confirmed {confirmed[n]}")
            if not clear_at or clear_at[-1] < enabled[-1]:
                failures.append(f"{name}: node {n}: set brake not cleared after its last enable (cleared at {clear_at}, "
                                f"last enable at {enabled[-1]})")
            if set_at and clear_at:
                torque_outside = [e for i, e in enumerate(ev) if e[0] == "cw" and e[2] != 0 and not set_at[0] < i < clear_at[-1]]
                if torque_outside:
                    failures.append(f"{name}: node {n}: torque {torque_outside[0][2]} commanded while its brake was not held by the test")

    def run_can(name, faults):
        """stewartd --brake-test against the drive simulator with these
        faults, the bus dumped: (result, record, (dump, path)); None when the
        simulator did not start."""
        sim, dump = start_can(name, faults)
        if sim is None:
            return None, None, None
        try:
            r, rec = run_stewartd(name, "can")
        finally:
            stop_dump(dump)
            stop(sim)
        return r, rec, dump

    # 0. The sim backend: the reference figures.
    r_sim, rec_sim = run_stewartd("sim", "sim")
    sim_legs = parse_report(r_sim.stdout)
    if r_sim.returncode != 0 or len(sim_legs) != 6:
        failures.append(f"sim backend: exit {r_sim.returncode}, {len(sim_legs)} legs reported")

    # 1, 2. Brakes that hold, on CAN.
    r, rec, dump = run_can("holds", [])
    if r is None:
        return 1
    legs = parse_report(r.stdout)
    if r.returncode != 0 or [legs.get(i, (0, 0, ""))[2] for i in range(1, 7)] != ["holds"] * 6:
        failures.append(f"holding brakes on CAN: exit {r.returncode}, verdicts {legs}")
    if 'result = "pass"' not in rec:
        failures.append("holding brakes on CAN: the record does not say pass")
    for i in range(1, 7):
        if i in legs and i in sim_legs and legs[i][0] is not None and sim_legs[i][0] is not None:
            d = max(abs(legs[i][0] - sim_legs[i][0]), abs(legs[i][1] - sim_legs[i][1]))
            if d > 0.1:
                failures.append(f"leg {i}: CAN travel {legs[i][:2]} mm, sim backend {sim_legs[i][:2]} mm: {d:.2f} mm apart (at most 0.1)")
    bus_checks("holds", decode(dump[1]), set(range(1, 7)))

    # 3. Leg 3's brake worn.
    r, rec, dump = run_can("slips", ["brake-slip@0:3"])
    if r is None:
        return 1
    legs = parse_report(r.stdout)
    verdicts = [legs.get(i, (0, 0, "?"))[2] for i in range(1, 7)]
    if r.returncode != 1 or verdicts != ["holds", "holds", "SLIPS", "not tested", "not tested", "not tested"]:
        failures.append(f"leg 3's worn brake: exit {r.returncode} (expected 1), verdicts {verdicts}")
    if 'result = "fail"' not in rec:
        failures.append("leg 3's worn brake: the record does not say fail")
    bus_checks("slips", decode(dump[1]), set(range(1, 7)))

    # 4. Leg 2 without 0x60FE.
    r, rec, dump = run_can("no-object", ["no-object@0:2:0x60FE"])
    if r is None:
        return 1
    if r.returncode != 1 or not re.search(r"leg 2 .*0x60FE", r.stdout + r.stderr):
        failures.append(f"leg 2 without 0x60FE: exit {r.returncode} (expected 1), no reason naming leg 2 and 0x60FE")
    decoded = decode(dump[1])
    bus_checks("no-object", decoded, set())
    leg1 = [(e[1], e[2]) for e in decoded[0][1] if e[0] == "sdo"]
    if leg1[-1:] != [(2, 0)] or (1, 1) not in leg1 or (1, 0) not in leg1:
        failures.append(f"leg 2 without 0x60FE: leg 1's set brake not released again (its 0x60FE writes {leg1})")

    for p in procs:
        if p.poll() is None:
            p.kill()
    for f in failures:
        print("FAIL: " + f)
    print("brake test on CAN: " + ("ok" if not failures else f"{len(failures)} check(s) failed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
