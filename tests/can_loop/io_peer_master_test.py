#!/usr/bin/env python3
"""stewartd (the real CAN master) against the independent CiA 401 module
peer: stewart-drive-sim plays the six drives (no --io-module), and
tests/can_loop/cia401_peer.py (Python, written from the specifications,
sharing no code with the master) plays the I/O module, node 20 on bus 0,
whose input group 1 carries the base's emergency-stop chain (bit 0, role
estop_chain) and a gate interlock (bit 1, role interlock). Each row is one
lockstep run of the trajectory (tests/can_loop/neutral_sine.csv), the bus
of the module dumped (`stewart-can dump` on the user-space bus, `candump
-L` on SocketCAN) and decoded:

  healthy    the lines stay closed: the master boots the module (NMT reset,
             0x1000, 0x6000 sub 0, its heartbeat 0x1017 and consumer 0x1016,
             TPDO1 type 254 with a 100 ms event timer, NMT start), engages,
             tracks, parks: exit 0, no line ever read open once heard, the
             peer saw no protocol violation;
  estop      the peer opens the chain (--fault io-input@S:20:1.0) while
             ENGAGED: FAULT emergency-stop, FAULT_HOLD, every drive
             disabled (its last controlword without "enable operation"),
             exit 1 (the fault matrix's estop row on CAN);
  interlock  the gate opens (io-input@S:20:1.1) while ENGAGED: a park
             (PARKING, PARKED), no fault, exit 0 (the matrix's gate row);
  silent     the module goes silent (io-silent@S:20) while ENGAGED: its
             heartbeat is lost, both its lines read open, the chain among
             them: emergency-stop, exit 1.

Measured on the bus, in SYNCs (x the period = ms of loop time): from the
peer's TPDO1 (0x194) whose data first shows the line open to the first
RPDO1 (0x201..) of a drive on that bus whose controlword changes (estop:
the disable), and for the interlock to the first cycle of the park (the
log's first PARKING record, placed on the bus by its SYNC: the log has one
record per SYNC). Bounded by --max-stop-ms (the matrix measures 6 ms at
1 kHz for an estop: the 5 ms debounce and one cycle).

  io_peer_master_test.py --stewartd BIN --drive-sim BIN --python PY --platform TOML --trajectory CSV --out DIR
      [--stewart-can BIN] [--bus udp:DIR|socketcan:IF --bus ...] [--rows healthy,estop,interlock,silent]
      [--max-stop-ms 20] [--fault-at S] [--duration S] [--timeout-scale X]

Without --bus: two user-space buses in a temporary directory (needs
--stewart-can for the dump). Exit 0 pass, 1 a check failed.
"""
import argparse
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from types import SimpleNamespace

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import closed_loop  # noqa: E402  (can_config, log_complete, wait_candump: the CAN loop's own helpers)

NODE = 20
TPDO1 = 0x180 + NODE
SYNC = 0x080
ESTOP_BIT, GATE_BIT = 0, 1
ENABLE_OPERATION = 0x000F
INPUT_TIMEOUT_MS = 300  # [safety] input_timeout's default (0.3 s): a line not confirmed this long reads open

SAFETY = f"""[safety]
[safety.inputs.estop]
role = "estop_chain"
source = "io"
bus = 0
node = {NODE}
group = 1
bit = {ESTOP_BIT}
[safety.inputs.gate]
role = "interlock"
source = "io"
bus = 0
node = {NODE}
group = 1
bit = {GATE_BIT}
"""

FRAME = re.compile(r"\(\d+\.\d+\) \S+ ([0-9A-Fa-f]{3})#([0-9A-Fa-f]*)")


def config(a, buses, platform):
    ns = SimpleNamespace(bus=buses, rate=1000.0, feedback_timeout=0.0, relaxed_timing=False,
                         sdo_timeout=a.sdo_timeout, heartbeat_ms=20, lockstep_timeout=a.lockstep_timeout,
                         heartbeat_timeout_ms=a.heartbeat_timeout_ms, master_heartbeat_ms=20,
                         boot_timeout=a.boot_timeout)
    return closed_loop.can_config(ns, platform) + SAFETY


def decode(path):
    """[(cob, data)] of the dump, in its order (the master's frames keep
    theirs; the peer's interleave with them as they came)."""
    out = []
    with open(path, encoding="ascii", errors="replace") as f:
        for line in f:
            m = FRAME.match(line.strip())
            if m:
                out.append((int(m.group(1), 16), bytes.fromhex(m.group(2))))
    return out


def master_frame(cob):
    """A frame the master sends (NMT aside): SYNC, an RPDO, an SDO request, its heartbeat."""
    return cob == SYNC or cob == 0x77F or (cob >> 7) in (0x4, 0x6, 0x8, 0xA, 0xC)


def read_log(path):
    rows = []
    with open(path, encoding="utf-8") as f:
        lines = [l.rstrip("\n").split(",") for l in f if not l.startswith("#")]
    head = {n: i for i, n in enumerate(lines[0])}
    for r in lines[1:]:
        rows.append({n: r[i] for n, i in head.items()})
    return rows


def stop(p, timeout=10):
    """SIGTERM, and SIGKILL after `timeout` s (a process that hangs on its way out)."""
    if p.poll() is None:
        p.terminate()
    try:
        return p.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        return p.wait()


def wait_file_quiet(path, quiet=0.5, bound=20.0):
    """Until `path` has not grown for `quiet` s, at most `bound` s: the dump
    falls behind a lockstep run and prints what it still has queued (frames
    queued at its SIGTERM would be lost; brake_test_test.py's stop_dump)."""
    deadline, size, since = time.monotonic() + bound, -1, time.monotonic()
    while time.monotonic() < deadline and time.monotonic() - since < quiet:
        s = os.path.getsize(path) if os.path.exists(path) else 0
        if s != size:
            size, since = s, time.monotonic()
        time.sleep(0.05)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--drive-sim", required=True)
    ap.add_argument("--stewart-can", default="", help="for the dump of a user-space bus")
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--platform", required=True)
    ap.add_argument("--trajectory", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--bus", action="append", default=[])
    ap.add_argument("--rows", default="healthy,estop,interlock,silent")
    ap.add_argument("--max-stop-ms", type=float, default=20.0,
                    help="[ms of loop time] the bound on TPDO1 (line open) -> the first reaction command")
    ap.add_argument("--fault-at", type=float, default=4.5,
                    help="[s of module time since the first SYNC] when the peer's knob acts (ENGAGED from ~3.8 s)")
    ap.add_argument("--duration", type=float, default=6.0, help="[s of loop time] stewartd --duration")
    ap.add_argument("--sdo-timeout", type=float, default=0.2)
    ap.add_argument("--boot-timeout", type=float, default=5.0)
    ap.add_argument("--lockstep-timeout", type=float, default=0.5)
    # 300 ms of loop time (the fault matrix: 60): lockstep runs ~2x faster
    # than the wall clock here and the peer is not one of the nodes it waits
    # for; a Python process starved for ~30 ms on a loaded machine would
    # otherwise be a lost module (its lines open: a false emergency stop).
    # 300 is also how old its TPDO1 may be (3 event periods).
    ap.add_argument("--heartbeat-timeout-ms", type=int, default=300)
    ap.add_argument("--timeout-scale", type=float, default=1.0,
                    help="x every wall-clock bound (an emulated guest runs 10-40x slower)")
    a = ap.parse_args(argv)
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    platform = os.path.abspath(a.platform)
    rows = [r for r in a.rows.split(",") if r]
    unknown = set(rows) - {"healthy", "estop", "interlock", "silent"}
    if unknown:
        ap.error(f"--rows: unknown {sorted(unknown)}")
    # The user-space buses' sockets in a short directory of their own: a
    # Unix socket path holds at most 107 bytes (fault_matrix.py's CanArgs).
    tmp = None
    buses = a.bus
    if not buses:
        tmp = tempfile.mkdtemp(prefix="iopm-")
        buses = [f"udp:{os.path.join(tmp, 'bus0')}", f"udp:{os.path.join(tmp, 'bus1')}"]
    a.udp = buses[0].startswith("udp:")
    # How stewartd names bus 0 in its summary ("can: NAME: sent N, ...").
    # (candump's trace is filtered: its RPDO1s and SYNCs are checked, not this count)
    a.bus0_name = (re.escape(buses[0]) if buses[0].startswith("udp:")
                   else r"(?:socketcan:)?" + re.escape(buses[0].split(":", 1)[-1]))
    if buses[0].startswith("udp:") and not a.stewart_can:
        ap.error("a user-space bus needs --stewart-can for the dump")
    results, failures = [], []
    try:
        for row in rows:
            r = run_row(a, row, buses, platform)
            results.append(r)
            failures += [f"{row}: {f}" for f in r["failures"]]
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)
    print("\n=== summary")
    lines = []
    for r in results:
        lines.append(f"{r['row']:9s} exit {r['exit']}, {r['wall']:.1f} s wall; {r.get('figure', '')}")
    for line in lines:
        print(line)
    with open(os.path.join(a.out, "results.txt"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines + [f"FAIL: {x}" for x in failures]) + "\n")
    for x in failures:
        print(f"FAIL: {x}")
    return 1 if failures else 0


def run_row(a, row, buses, platform):
    d = os.path.join(a.out, row)
    os.makedirs(d)
    res = {"row": row, "failures": [], "exit": None, "wall": 0.0}
    fail = res["failures"].append
    for spec in buses:
        if spec.startswith("udp:"):
            shutil.rmtree(spec[4:], ignore_errors=True)
            os.makedirs(spec[4:])
    cfg = os.path.join(d, "stewartd.toml")
    with open(cfg, "w", encoding="utf-8") as f:
        f.write(config(a, buses, platform))
    knob = {"healthy": [], "estop": [f"io-input@{a.fault_at}:{NODE}:1.{ESTOP_BIT}"],
            "interlock": [f"io-input@{a.fault_at}:{NODE}:1.{GATE_BIT}"], "silent": [f"io-silent@{a.fault_at}:{NODE}"]}[row]
    procs = []
    t_row = time.monotonic()
    scale = a.timeout_scale
    try:
        # 1. The module. --sync-idle 30: a stall of the peer (a loaded
        # machine) must not turn its clock to the wall clock (it counts
        # SYNCs, as the master's loop does in lockstep). --timeout: a bound
        # for a peer left running by a failed row (it is stopped below).
        peer_json = os.path.join(d, "peer.json")
        ready = os.path.join(d, "peer.ready")
        cmd = [a.python, os.path.join(HERE, "cia401_peer.py"), "--bus", buses[0], "--module", f"0:{NODE}:1:0",
               "--out", peer_json, "--timeout", str(300 * scale), "--sync-idle", "30", "--ready-file", ready]
        for k in knob:
            cmd += ["--fault", k]
        print(f"=== {row}\n+ " + " ".join(shlex.quote(x) for x in cmd), flush=True)
        peer = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=open(os.path.join(d, "peer.txt"), "w"))
        procs.append(peer)
        # 2. The drives (no --io-module: the module is the peer's).
        sim_txt = os.path.join(d, "drive-sim.txt")
        cmd = [a.drive_sim, "--config", cfg, "--exit-after-idle", "30", "--record-inputs", os.path.join(d, "drives.csv")]
        print("+ " + " ".join(shlex.quote(x) for x in cmd), flush=True)
        sim = subprocess.Popen(cmd, stdout=open(sim_txt, "w"), stderr=subprocess.STDOUT)
        procs.append(sim)
        # Both up: a bound for a hung start (an emulated guest takes seconds
        # to start Python), not a timing claim.
        deadline = time.monotonic() + 60 * scale
        while time.monotonic() < deadline and peer.poll() is None and sim.poll() is None:
            if os.path.exists(ready) and "ready:" in open(sim_txt, encoding="utf-8", errors="replace").read():
                break
            time.sleep(0.05)
        if not os.path.exists(ready) or peer.poll() is not None or sim.poll() is not None:
            fail(f"the peer or the drive simulator did not start (peer {peer.poll()}, drive-sim {sim.poll()})")
            return res
        # 3. The dump of bus 0 (the module's and drives 1-3's), once it is on the bus.
        dump_path, dump_tmp = os.path.join(d, "bus0.log"), None
        spec = buses[0]
        if spec.startswith("udp:"):
            bus_dir = spec[4:]
            socks = lambda: len([n for n in os.listdir(bus_dir) if n.endswith(".sock")])  # noqa: E731
            before = socks()
            dump = subprocess.Popen([a.stewart_can, "dump", spec], stdout=open(dump_path, "w"), stderr=subprocess.STDOUT)
            procs.append(dump)
            # Its socket in the directory: it is on the bus (bounded as the start above).
            while socks() == before and dump.poll() is None and time.monotonic() < deadline:
                time.sleep(0.01)
        else:
            iface = spec.split(":", 1)[1] if ":" in spec else spec
            # As closed_loop.py --candump: SCHED_FIFO above the loop where
            # allowed, a large receive buffer, -d to report what it lost.
            # Only what is decoded (kernel filters: SYNC, the module's TPDO1,
            # the RPDO1s), into the guest's own tmpfs, copied out at the end:
            # written straight into the 9p --out folder the trace lost a
            # fifth of the SYNCs in a TCG guest (candump blocked on writes).
            rt = ["chrt", "-f", "90"] if os.geteuid() == 0 and shutil.which("chrt") else []
            dump_tmp = tempfile.mkdtemp(prefix="iopm-dump-")
            dump_path = os.path.join(dump_tmp, "bus0.log")
            dump = subprocess.Popen(rt + ["candump", "-L", "-d", "-r", "8388608", f"{iface},080:7FF,{TPDO1:03X}:7FF,200:780"],
                                    stdout=open(dump_path, "w"), stderr=subprocess.DEVNULL)
            procs.append(dump)
            if not closed_loop.wait_candump([iface], timeout=30 * scale):
                fail("candump not seen in /proc/net/can/rcvlist_all")
        # 4. stewartd, lockstep. The bound is for a hang: the run takes ~1-3 s here.
        log = os.path.join(d, "stewartd.csv")
        args = [a.stewartd, "--config", cfg, "--speed", "max", "--trajectory", os.path.abspath(a.trajectory),
                "--duration", str(a.duration), "--log", log, "--no-status"]
        print("+ " + " ".join(shlex.quote(x) for x in args), flush=True)
        t0 = time.monotonic()
        with open(os.path.join(d, "stewartd.txt"), "w", encoding="utf-8") as err:
            p = subprocess.Popen(args, stdout=err, stderr=subprocess.STDOUT)
            procs.append(p)
            try:
                rc = p.wait(timeout=120 * scale)
            except subprocess.TimeoutExpired:
                p.kill()
                rc = p.wait()
                fail(f"stewartd did not finish within {120 * scale:.0f} s")
        res["wall"] = time.monotonic() - t0
        res["exit"] = rc
        text = open(os.path.join(d, "stewartd.txt"), encoding="utf-8", errors="replace").read()
        # The peer (it writes its record on SIGTERM) and the drives first:
        # 30 s after the last SYNC the peer's clock follows the wall clock
        # again and its heartbeats would keep the dump from going quiet.
        prc = stop(peer, timeout=10 * scale)
        stop(sim)
        wait_file_quiet(dump_path, bound=20 * scale)
        stop(dump)
        if dump_tmp:
            shutil.copy(dump_path, os.path.join(d, "bus0.log"))
            shutil.rmtree(dump_tmp, ignore_errors=True)
            dump_path = os.path.join(d, "bus0.log")
    finally:
        for q in procs:
            if q.poll() is None:
                stop(q)
    print(text.strip()[-1500:])
    check_row(a, row, res, d, rc, text, log, peer_json, prc, dump_path)
    res["wall_row"] = time.monotonic() - t_row
    return res


def check_row(a, row, res, d, rc, text, log, peer_json, prc, dump_path):
    fail = res["failures"].append
    want_rc = {"healthy": 0, "estop": 1, "interlock": 0, "silent": 1}[row]
    if rc != want_rc:
        fail(f"stewartd exited {rc}, expected {want_rc}")
    why = closed_loop.log_complete(log)
    if why:
        fail(f"log not complete: {why}")
        return
    recs = read_log(log)
    states = []
    for r in recs:
        if not states or states[-1] != r["state"]:
            states.append(r["state"])
    faults = sorted({r["fault"] for r in recs} - {"none"})
    print(f"states {states}, faults {faults}")
    # The peer: its record, no protocol violation, booted and watched as documented.
    try:
        peer = json.load(open(peer_json, encoding="utf-8"))
    except (OSError, ValueError) as e:
        fail(f"no peer record: {e}")
        return
    if prc != 0 or not peer.get("ok"):
        fail(f"the peer exited {prc}; violations: {peer.get('violations')}")
    mod = peer["modules"][f"0:{NODE}"]
    nmt = [x["cmd"] for x in mod["nmt"]]
    writes = {(w["index"], w["sub"]): w["value"] for w in mod["sdo_writes"]}
    fin = mod["final"]
    print(f"peer: NMT {nmt}, SDO writes {len(mod['sdo_writes'])}, TPDO1 sent {mod['tpdos'][0]}, "
          f"final {fin['tpdo1']}, 0x1017 {fin['0x1017']} ms, 0x1016.1 0x{fin['0x1016.1']:08X}, SYNCs {peer['syncs']}")
    if "reset-communication" not in nmt and "reset-node" not in nmt or "start" not in nmt:
        fail(f"the module was not reset and started: NMT {nmt}")
    if not fin["0x1017"] or not fin["0x1016.1"] & 0xFFFF:
        fail(f"the master did not set the module's heartbeat 0x1017 ({fin['0x1017']}) and consumer 0x1016 "
             f"(0x{fin['0x1016.1']:08X})")
    t1 = fin["tpdo1"]
    if t1["cobid"] != TPDO1 or t1["type"] != 254 or t1["event_timer"] != 100 or t1["map"] != [0x60000108]:
        fail(f"TPDO1 not as docs/can-backend.md maps it (0x{TPDO1:X}, type 254, event timer 100 ms, 0x6000 sub 1): {t1}")
    if ("0x1017", 0) not in writes:
        fail("the master did not write 0x1017")
    # The bus.
    frames = decode(dump_path)
    syncs = sum(1 for c, _ in frames if c == SYNC)
    print(f"bus 0: {len(frames)} frames, {syncs} SYNCs, the log {len(recs)} records")
    # The dump lost none of the master's frames: at least as many as
    # stewartd says it sent on bus 0 (NMT commands are not in that count; a
    # heartbeat or two may go out after it printed it), and one RPDO1 per
    # drive per SYNC: the SYNC counts below are the bus's.
    m = re.search(a.bus0_name + r": sent (\d+)", text)
    mine = sum(1 for c, _ in frames if master_frame(c))
    if "DROPCOUNT" in open(dump_path, encoding="ascii", errors="replace").read():
        fail("candump reports frames it dropped: the SYNC counts would be wrong")
    if a.udp and (not m or not int(m.group(1)) <= mine <= int(m.group(1)) + 2):
        fail(f"the dump has {mine} of the master's frames (NMT aside), stewartd sent {m.group(1) if m else '?'}: "
             f"it lost some, the SYNC counts would be wrong")
    per_node = {n: sum(1 for c, _ in frames if c == 0x200 + n) for n in (1, 2, 3)}
    if any(v != syncs for v in per_node.values()):
        fail(f"the dump has {syncs} SYNCs but RPDO1s {per_node}: one per drive per cycle expected")
    # The first enable command (controlword not 0) and the SYNCs before it;
    # the log's first ENGAGING record sent it.
    anchor, k = None, 0
    for c, data in frames:
        if c == SYNC:
            k += 1
        elif 0x201 <= c <= 0x206 and len(data) >= 2 and int.from_bytes(data[0:2], "little") != 0:
            rec = next((i for i, r in enumerate(recs) if r["state"] == "ENGAGING"), None)
            anchor = None if rec is None else (rec, k)
            break
    bit = {"estop": ESTOP_BIT, "interlock": GATE_BIT, "silent": None, "healthy": None}[row]
    i_open = k_open = None
    k = 0
    for i, (c, data) in enumerate(frames):
        if c == SYNC:
            k += 1
        elif c == TPDO1 and bit is not None and data and not (data[0] >> bit) & 1:
            i_open, k_open = i, k
            break
    open_col = [int(r["safety_open"]) for r in recs]
    if row == "healthy":
        # (PARKED first while the script's engage waits for the module's first TPDO1)
        if states[states[0] == "PARKED":] != ["ENGAGING", "ENGAGED", "PARKING", "PARKED"] or faults:
            fail(f"states {states}, faults {faults}: expected engage, track, park")
        if "(it never tracked)" in text:
            fail("the run never tracked the trajectory")
        heard = next((i for i, r in enumerate(recs) if r["state"] == "ENGAGED"), None)
        if heard is None or any(open_col[heard:]):
            fail("a line read open while ENGAGED or after (the lines stayed closed)")
        if any(c == TPDO1 and data and data[0] & 0x03 != 0x03 for c, data in frames):
            fail("a TPDO1 of the module showed a line open")
        n_tpdo = sum(1 for c, _ in frames if c == TPDO1)
        res["figure"] = f"module booted, TPDO1 {n_tpdo} times on the bus over {syncs} SYNCs"
        return
    # The fault rows: it landed while ENGAGED.
    k_fault = next((i for i, r in enumerate(recs) if r["state"] != "ENGAGED" and i > 0
                    and recs[i - 1]["state"] == "ENGAGED"), None)
    if k_fault is None:
        fail(f"the run did not leave ENGAGED: states {states}")
        return
    if row in ("estop", "silent"):
        if "emergency-stop" not in faults or "FAULT emergency-stop" not in text:
            fail(f"no emergency-stop latched (faults {faults})")
        if "FAULT_HOLD" not in states or states[-1] != "FAULT_HOLD":
            fail(f"states {states}: expected FAULT_HOLD to the end (the matrix's estop row)")
        # Every drive on this bus disabled, to the end of the dump.
        last_cw = {}
        for c, data in frames:
            if 0x201 <= c <= 0x206 and len(data) >= 2:
                last_cw[c - 0x200] = int.from_bytes(data[0:2], "little")
        if not last_cw or any((cw & 0x000F) == ENABLE_OPERATION for cw in last_cw.values()):
            fail(f"a drive still commanded 'enable operation' at the end: last controlwords "
                 f"{ {n: hex(v) for n, v in last_cw.items()} }")
        drives = open(os.path.join(d, "drives.csv")).read().splitlines()[-6:]
        if any(int(l.split(",")[2], 16) & 0x000F == ENABLE_OPERATION for l in drives):
            fail(f"stewart-drive-sim's record ends with a drive enabled: {drives}")
    else:
        if states[-2:] != ["PARKING", "PARKED"] or faults or recs[k_fault]["state"] != "PARKING":
            fail(f"states {states}, faults {faults}: expected a park from ENGAGED, no fault")
    if row == "silent":
        # No TPDO showing the line open: the module went quiet. From its
        # last TPDO1: its lines are not confirmed input_timeout (0.3 s)
        # after it, before its heartbeat is missed (it came later).
        last = max((i for i, (c, _) in enumerate(frames) if c == TPDO1), default=None)
        if last is None:
            fail("the module never sent a TPDO1")
            return
        i_open = last
        k_open = sum(1 for c, _ in frames[:last] if c == SYNC)
    if i_open is None:
        fail("no TPDO1 of the module showed the line open")
        return
    # The reaction's first command on this bus.
    if row in ("estop", "silent"):
        prev, k, found = {}, k_open, None
        for c, data in frames[i_open + 1:]:
            if c == SYNC:
                k += 1
            elif 0x201 <= c <= 0x206 and len(data) >= 2:
                cw = int.from_bytes(data[0:2], "little")
                n = c - 0x200
                if n in prev and cw != prev[n]:
                    found = (k, n, prev[n], cw)
                    break
                prev[n] = cw
        if found is None:
            fail("no drive's controlword changed after the TPDO1")
            return
        k_react, n, before, after = found
        what = f"node {n}'s controlword 0x{before:04X} -> 0x{after:04X}"
        # The placement of the log on the bus that the interlock row uses,
        # checked here: the fault's first record sent this disable.
        if anchor is None or k_fault + anchor[1] - anchor[0] != k_react:
            fail(f"the log's record {k_fault} (the fault's first) placed at SYNC "
                 f"{None if anchor is None else k_fault + anchor[1] - anchor[0]}, the disable is after SYNC {k_react}")
    else:
        # The park is in the forces, not the controlword: its first cycle
        # is the log's first PARKING record, placed on the bus by the log's
        # first ENGAGING record, whose commands are the first controlword
        # that is not 0 (one record per cycle, one SYNC per cycle).
        if anchor is None:
            fail("no first enable command on the bus to place the log's records on it")
            return
        k_react = k_fault + anchor[1] - anchor[0]
        what = f"the first PARKING cycle's commands (log record {k_fault}, record {anchor[0]} = the first enable command after SYNC {anchor[1]})"
    if row == "silent":
        n_syncs = k_react - k_open
        res["figure"] = f"the module's last TPDO1 0x194 -> {what}: {n_syncs} SYNCs = {n_syncs} ms of loop time"
    else:
        # From the input's change: the peer opens the line at the SYNC its
        # clock (SYNC count x 1 ms, the first SYNC at 0) reaches --fault-at,
        # and sends the TPDO1 in answer to that SYNC. Where the TPDO1 sits in
        # the dump is printed beside it, not asserted: a lagging dump takes a
        # user-space bus's senders in the order their backlogs reach it (it
        # once put the TPDO1 4 SYNCs late: 1 SYNC to the disable, inside the
        # 5 ms debounce); on SocketCAN (candump) its order is the bus's.
        k_in = round(a.fault_at * 1000.0) + 1
        n_syncs = k_react - k_in
        res["figure"] = (f"the input opened (SYNC {k_in}, the peer's TPDO1) -> {what}: {n_syncs} SYNCs = {n_syncs} ms "
                         f"of loop time (from the TPDO1's place in the dump: {k_react - k_open})")
    ms = float(n_syncs)
    print(res["figure"])
    bound = a.max_stop_ms if row != "silent" else a.max_stop_ms + INPUT_TIMEOUT_MS
    if not 0 < ms <= bound:
        fail(f"{res['figure']}: outside (0, {bound}] ms")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
