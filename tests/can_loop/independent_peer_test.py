#!/usr/bin/env python3
"""stewartd's CAN backend against six drives that share no code with it
(tests/can_loop/cia402_peer.py, written from CiA 301/402 and docs/can-backend.md).

The peer's legs never move, so the master must: boot every drive with the
objects docs/can-backend.md ("Boot", "PDOs") lists, NMT-start it, step it
through Shutdown 0x06 -> Switch on 0x07 -> Enable operation 0x0F, command
torque, latch a motion fault (following-error, or oscillation) once the
reference moves away from the stuck legs, and quick-stop (0x0002) or disable
(0x0000) the drives; stewartd exits 1 naming the fault. The peer must have seen
no protocol violation (its own exit status).

  independent_peer_test.py --stewartd BIN --base-config firmware/config/stewartd-can-udp.toml
                           --out DIR [--python PY] [--run-timeout S]

Runtime: about 1 s of wall time idle (boot ~0.1 s, then ~1350 lockstep cycles:
the following error trips at t ~1.24 s of loop time, FAULT_HOLD ends the run
0.1 s later; lockstep runs faster than real time). --run-timeout (60 s) bounds
stewartd only against a hang: a lockstep cycle waits at most lockstep_timeout
(0.1 s) for the peer, so even 1400 cycles that all time out take 140 s -- a
run that slow has failed anyway, and 60 s is ~50x the idle runtime, room for a
loaded 2-core machine. The peer's own --timeout is the run timeout + 30 s, so
it always outlives stewartd and writes its JSON; the CTest TIMEOUT (180 s) is
above both.
"""
import argparse
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time

try:
    import tomllib
except ImportError:                      # Python < 3.11
    tomllib = None

HERE = os.path.dirname(os.path.abspath(__file__))
FAULT = re.compile(r"FAULT ([a-z-]+) on leg (\d)")
MOTION_FAULTS = ("following-error", "oscillation")


def fail(msg):
    print(f"independent_peer: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def load_toml(path):
    if tomllib is None:
        fail("needs Python >= 3.11 (tomllib) to read the configuration")
    with open(path, "rb") as f:
        return tomllib.load(f)


def rot(a, b, g):
    ca, sa, cb, sb, cg, sg = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(g), math.sin(g)
    # R = Rz(g) Ry(b) Rx(a)
    return [[cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa],
            [sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa],
            [-sb, cb * sa, cb * ca]]


def park_counts(platform, drive):
    """Leg lengths at the park pose, in counts (docs/can-backend.md scaling)."""
    p = platform["platform"]
    geo = p["geometry"]
    if "base_joints" in geo:
        base, top = geo["base_joints"], geo["top_joints"]
    else:
        base = [[geo["base_radius"] * math.cos(math.radians(a)), geo["base_radius"] * math.sin(math.radians(a)), 0.0]
                for a in geo["base_angles_deg"]]
        top = [[geo["top_radius"] * math.cos(math.radians(a)), geo["top_radius"] * math.sin(math.radians(a)), 0.0]
               for a in geo["top_angles_deg"]]
    x, y, z, a, b, g = p["poses"]["park"]
    r = rot(a, b, g)
    cpm = drive.get("counts_per_metre", p["actuator"]["counts_per_metre"])
    zo = drive.get("zero_offset", p["legs"]["hard_min"])
    zo = zo if isinstance(zo, list) else [zo] * 6
    out = []
    for i in range(6):
        t = [sum(r[j][k] * top[i][k] for k in range(3)) for j in range(3)]
        d = [x + t[0] - base[i][0], y + t[1] - base[i][1], z + t[2] - base[i][2]]
        out.append(round((math.sqrt(sum(c * c for c in d)) - zo[i]) * cpm))
    return out


def is_subsequence(needles, hay):
    it = iter(hay)
    return all(any(n == h for h in it) for n in needles)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--base-config", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--run-timeout", type=float, default=60.0)
    a = ap.parse_args()

    out = os.path.abspath(a.out)
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    base_dir = os.path.dirname(os.path.abspath(a.base_config))
    with open(a.base_config, encoding="utf-8") as f:
        text = f.read()
    cfg = load_toml(a.base_config)
    can = cfg.get("can", {})
    nbus = len([s for s in can.get("buses", "can0").split(",") if s.strip()])
    bus_dirs = [os.path.join(out, f"bus{i}") for i in range(nbus)]
    for d in bus_dirs:
        os.makedirs(d)
    platform_file = os.path.normpath(os.path.join(base_dir, cfg["platform_file"]))

    # the derived configuration: same file, buses in the build tree, absolute
    # platform file, lockstep on
    def sub(pattern, repl, s):
        s2, n = re.subn(pattern, repl, s, count=1, flags=re.M)
        if n != 1:
            fail(f"{a.base_config}: no line matching {pattern!r}")
        return s2
    text = sub(r"^platform_file\s*=.*$", f'platform_file = "{platform_file}"', text)
    text = sub(r"^buses\s*=.*$", 'buses = "' + ", ".join("udp:" + d for d in bus_dirs) + '"', text)
    text = sub(r"^lockstep\s*=.*$", "lockstep = true", text)
    config = os.path.join(out, "stewartd.toml")
    with open(config, "w", encoding="utf-8") as f:
        f.write("# Generated by tests/can_loop/independent_peer_test.py from " + os.path.abspath(a.base_config) + "\n")
        f.write(text)

    platform = load_toml(platform_file)
    drive_cfg = can.get("drive", {})
    act = platform["platform"]["actuator"]
    leg_bus = can.get("leg_bus", [0] * 6)
    leg_node = can.get("leg_node", [1, 2, 3, 4, 5, 6])
    if sorted(leg_node) != [1, 2, 3, 4, 5, 6]:
        fail("the peer is nodes 1..6; the base configuration's leg_node is " + str(leg_node))
    node_bus = [0] * 6
    for leg in range(6):
        node_bus[leg_node[leg] - 1] = leg_bus[leg]
    master_node = can.get("master_node", 127)
    hb_ms = can.get("heartbeat_ms", 20)
    mhb_ms = can.get("master_heartbeat_ms", 20)
    velocity_pdo = can.get("velocity_pdo", False)
    max_torque = drive_cfg.get("max_torque_permille", round(1000 * act["peak_torque_ratio"]))
    rate = cfg.get("loop", {}).get("rate_hz", 1000.0)
    counts = park_counts(platform, drive_cfg)
    node_counts = [0] * 6
    for leg in range(6):
        node_counts[leg_node[leg] - 1] = counts[leg]

    # the peer
    peer_json = os.path.join(out, "peer.json")
    ready = os.path.join(out, "peer.ready")
    peer_cmd = [a.python, os.path.join(HERE, "cia402_peer.py"), "--out", peer_json,
                "--leg-bus", ",".join(map(str, node_bus)), "--timeout", str(a.run_timeout + 30),
                "--position-counts", ",".join(map(str, node_counts)), "--sync-period-us", str(round(1e6 / rate)),
                "--master-node", str(master_node), "--ready-file", ready]
    for d in bus_dirs:
        peer_cmd += ["--bus", d]
    peer_err = open(os.path.join(out, "peer.stderr"), "w")
    peer = subprocess.Popen(peer_cmd, stdout=peer_err, stderr=subprocess.STDOUT)
    t0 = time.monotonic()
    while not os.path.exists(ready):
        if peer.poll() is not None:
            fail(f"the peer exited {peer.returncode} before it was ready: see {peer_err.name}")
        if time.monotonic() - t0 > 20:
            peer.kill()
            fail("the peer did not get ready in 20 s")
        time.sleep(0.02)

    # stewartd
    sd_cmd = [a.stewartd, "--config", config, "--trajectory", "paper", "--speed", "max", "--no-status",
              "--log", os.path.join(out, "stewartd.csv")]
    t1 = time.monotonic()
    try:
        sd = subprocess.run(sd_cmd, capture_output=True, text=True, timeout=a.run_timeout)
        rc, sd_out = sd.returncode, sd.stdout + sd.stderr
    except subprocess.TimeoutExpired as e:
        rc, sd_out = None, (e.stdout or b"").decode() + (e.stderr or b"").decode()
    run_s = time.monotonic() - t1
    with open(os.path.join(out, "stewartd.out"), "w", encoding="utf-8") as f:
        f.write(sd_out)
    peer.send_signal(signal.SIGTERM)
    try:
        peer_rc = peer.wait(timeout=20)
    except subprocess.TimeoutExpired:
        peer.kill()
        peer_rc = None
    peer_err.close()
    with open(peer_err.name, encoding="utf-8") as f:
        peer_text = f.read()

    problems = []
    if rc is None:
        problems.append(f"stewartd did not exit within {a.run_timeout} s")
    elif rc != 1:
        problems.append(f"stewartd exit {rc}, expected 1 (a latched fault)")
    m = FAULT.search(sd_out)
    fault = m.group(0) if m else None
    if not m:
        problems.append("stewartd named no fault (no 'FAULT <name> on leg N')")
    elif m.group(1) not in MOTION_FAULTS:
        problems.append(f"stewartd latched '{m.group(1)}', expected one of {', '.join(MOTION_FAULTS)}")
    if peer_rc != 0:
        problems.append(f"the peer exited {peer_rc} (1 = protocol violations, 3 = its timeout)")
    if not os.path.exists(peer_json):
        fail("; ".join(problems + ["the peer wrote no JSON"]) + f"\n{sd_out}\n{peer_text}")
    with open(peer_json, encoding="utf-8") as f:
        s = json.load(f)
    problems += [f"peer: {v}" for v in s["violations"]]

    # what docs/can-backend.md says the master does at boot, per drive
    def h(x):
        return f"0x{x:04X}"
    for node in range(1, 7):
        rec = s["nodes"][str(node)]
        where = f"node {node}"
        writes = [(w["index"], w["sub"], w["value"]) for w in rec["sdo_writes"]]
        reads = [(r["index"], r["sub"]) for r in rec["sdo_reads"]]
        for obj in ("0x1000", "0x6502", "0x6076", "0x1008"):
            if (obj, 0) not in reads:
                problems.append(f"{where}: {obj} never read")
        for sub in (1, 2, 3, 4):
            if ("0x1018", sub) not in reads:
                problems.append(f"{where}: identity 0x1018 sub {sub} never read")
        # The device name is 26 bytes: the whole segmented upload, and stewartd prints it.
        if rec.get("segments_sent") != 4:
            problems.append(f"{where}: {rec.get('segments_sent')} upload segments of 0x1008 sent, expected 4")
        if f'(node {node} on ' not in sd_out or '"CiA 402 test peer (Python)" vendor' not in sd_out:
            problems.append(f"{where}: stewartd did not print the drive's identity and name")
        want = [("0x1017", 0, hb_ms), ("0x1016", 1, (master_node << 16) | (3 * mhb_ms)),
                ("0x6072", 0, max_torque), ("0x6060", 0, 10)]
        for w in want:
            if w not in writes:
                problems.append(f"{where}: no SDO write {w[0]}:{w[1]} = {w[2]} (got "
                                f"{[x[2] for x in writes if x[:2] == w[:2]]})")
        mode_w = [w["seq"] for w in rec["sdo_writes"] if (w["index"], w["sub"], w["value"]) == ("0x6060", 0, 10)]
        if mode_w and not any(r["index"] == "0x6061" and r["seq"] > mode_w[-1] and r["value"] == 10
                              for r in rec["sdo_reads"]):
            problems.append(f"{where}: 0x6061 not read back (= 10) after 0x6060 = 10")
        # CiA 301 re-mapping order: COB-ID invalid -> count 0 -> entries -> count -> type 1 -> COB-ID valid
        def remap(comm, mapi, cobid, entries):
            seq = [(h(comm), 1, cobid | 0x80000000), (h(mapi), 0, 0)]
            seq += [(h(mapi), k + 1, e) for k, e in enumerate(entries)]
            seq += [(h(mapi), 0, len(entries)), (h(comm), 2, 1), (h(comm), 1, cobid)]
            return seq
        pdos = [("RPDO1", remap(0x1400, 0x1600, 0x200 + node, [0x60400010, 0x60710010])),
                ("TPDO1", remap(0x1800, 0x1A00, 0x180 + node, [0x60410010, 0x60640020, 0x60770010]))]
        if velocity_pdo:
            pdos.append(("TPDO2", remap(0x1801, 0x1A01, 0x280 + node, [0x606C0020])))
        for name, seq in pdos:
            if not is_subsequence(seq, writes):
                problems.append(f"{where}: {name} not re-mapped in the CiA 301 order {seq}")
        # every other PDO disabled (the peer's power-on mapping has them all valid)
        fin = rec["final"]
        unused = [("RPDO", k) for k in (1, 2, 3)] + [("TPDO", k) for k in ((2, 3) if velocity_pdo else (1, 2, 3))]
        for kind, k in unused:
            cob = fin["rpdo" if kind == "RPDO" else "tpdo"][k]["cobid"]
            if not cob & 0x80000000:
                problems.append(f"{where}: {kind}{k + 1} left valid (COB-ID 0x{cob:08X}); the doc says disabled")
        if rec["tpdos"][1:] != [0, 0, 0] and not velocity_pdo:
            problems.append(f"{where}: TPDOs other than TPDO1 were sent: {rec['tpdos']}")
        bad_nmt = [w for w in rec["sdo_writes"] if w["nmt"] != 0x7F]
        if bad_nmt:
            problems.append(f"{where}: SDO writes outside pre-operational: {bad_nmt[:3]}")
        # NMT start
        if not any(e["name"] == "start" and e["node"] in (0, node) and e["bus"] == rec["bus"] for e in s["nmt"]):
            problems.append(f"{where}: no NMT start")
        # the enable sequence, torque, and the stop after the fault
        runs = [cw for cw, _ in rec["controlwords"]]
        shut = [i for i, cw in enumerate(runs) if cw & 0x87 == 0x06]
        on = [i for i, cw in enumerate(runs) if cw & 0x8F == 0x07]
        en = [i for i, cw in enumerate(runs) if cw & 0x8F == 0x0F]
        if not (shut and on and en and shut[0] < on[0] < en[0]):
            problems.append(f"{where}: no Shutdown -> Switch on -> Enable operation in {[h(c) for c in runs]}")
        if not is_subsequence(["ready-to-switch-on", "switched-on", "operation-enabled"], rec["states"]):
            problems.append(f"{where}: states {rec['states']}")
        if rec["nonzero_torque_syncs_enabled"] == 0:
            problems.append(f"{where}: no non-zero target torque while operation enabled")
        if en:
            after = runs[en[-1] + 1:]
            if not any(cw & 0x86 == 0x02 or cw & 0x82 == 0x00 for cw in after):
                problems.append(f"{where}: no quick stop / disable voltage after enable: {[h(c) for c in runs]}")
        if fin["state"] == "operation-enabled":
            problems.append(f"{where}: still operation enabled at the end")

    syncs = s["syncs"]
    mhb = [x["count"] for x in s["master_heartbeats"]]
    if min(mhb) == 0:
        problems.append(f"no master heartbeat on some bus: {mhb}")
    stops = sorted({h(cw) for n in s["nodes"].values() for cw, _ in n["controlwords"]
                    if cw & 0x86 == 0x02 or cw & 0x82 == 0x00})
    maxtq = max(n["max_abs_target_torque_enabled"] for n in s["nodes"].values())
    nwrites = [len(n["sdo_writes"]) for n in s["nodes"].values()]
    if problems:
        print("\n".join(f"independent_peer: FAIL: {p}" for p in problems), file=sys.stderr)
        print(f"--- stewartd ({' '.join(sd_cmd)}):\n{sd_out}--- peer:\n{peer_text}", file=sys.stderr)
        print(f"(everything is in {out})", file=sys.stderr)
        return 1
    print(f"independent_peer: ok: stewartd exit 1 with '{fault}' after {run_s:.2f} s wall; 6 drives booted "
          f"({min(nwrites)}..{max(nwrites)} SDO writes each, remap order per CiA 301, unused PDOs disabled), "
          f"NMT start, 0x06 -> 0x07 -> 0x0F on every node, max |target torque| {maxtq} (0.1 %), "
          f"then {'/'.join(stops)}; SYNCs {syncs}, master heartbeats {mhb}; peer: no violation")
    return 0


if __name__ == "__main__":
    sys.exit(main())
