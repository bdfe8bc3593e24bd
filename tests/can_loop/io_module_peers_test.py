#!/usr/bin/env python3
"""One CiA 401 I/O module script, played as a master against two modules
that share no code: stewart-drive-sim --io-module (C++, drive_sim::
SimulatedIoModule) and cia401_peer.py (Python, from the specifications),
each on its own user-space bus. The script is the protocol of issue 25 as
a master sees it (docs/can-backend.md): both must pass it alike, so a
misreading in either shows as a difference here.

The script (node 20, two input groups, one output group; SYNC-paced: after
each SYNC an SDO read of 0x6200 sub 1 is the barrier that says the module
has taken it, and reads the outputs the SYNC left):
  boot-up [00]; 0x1000 = 0x000F0191 (low 16 bits 401); 0x1018 sub 0 = 4;
  0x6000 sub 0 = 2, sub 1..2 = 0xFF (closed); 0x6200 sub 0 = 1; 0x1008 a
  segmented string; NMT reset communication -> boot-up again;
  the master's writes: 0x1017 = 20, 0x1016 sub 1 = 127 / 60 ms, TPDO1 =
  0x6000 sub 1..2 (type 254, inhibit 0, event timer 100 ms), RPDO1 =
  0x6200 sub 1 (type 1), PDOs 2..4 disabled; one SYNC; NMT start;
  TPDO1 [FF FF] at once, then at SYNC 100 and 200 (+-1: when within a period
  the timer fires differs); the knob io-input@0.25:20:2.3 -> [FF F7] at SYNC
  250 exactly, closed again at 0.32 -> [FF FF] at 320; its heartbeat every
  20 SYNCs, "operational"; an RPDO1 taken at the SYNC after it, not before;
  the master's heartbeat stops after SYNC 440: outputs 0 between SYNC 499 and
  502 (3 x 20 ms), one EMCY 0x8130, later RPDOs not applied; the heartbeat
  back: EMCY 0x0000, the outputs of that cycle's RPDO; NMT pre-operational:
  outputs 0, no TPDO1 in 150 SYNCs; the module's own record (rec-io.csv /
  the peer's JSON) has the changes with their causes.

  io_module_peers_test.py --drive-sim BIN --config FILE --python PY --out DIR [--only sim|peer]
                          [--bus socketcan:vcan0]   (default: a user-space bus per module under DIR)

Exit 0 when both pass; 1 with every failed check listed. Wall time: ~2-10 s
per module; each wait has its own bound (20 s for a boot, 5 s for an SDO
reply), generous for a loaded 2-core machine.
"""
import argparse
import os
import signal
import subprocess
import sys
import time
import json

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from cia401_peer import open_bus  # noqa: E402  the transports only (udp: and SocketCAN), no CANopen

NODE, MASTER = 20, 127


class Failed(Exception):
    pass


class Master:
    def __init__(self, spec, name):
        self.name = name
        self.bus = open_bus(0, spec, lambda text: None)
        self.sync = -1                  # index of the last SYNC sent
        self.log = []                   # (sync, id, data) of everything received
        self.failures = []

    def check(self, ok, what):
        print(f"  [{self.name}] {'ok  ' if ok else 'FAIL'} {what}", flush=True)
        if not ok:
            self.failures.append(what)
        return ok

    def pump(self, until=None, limit=5.0):
        """Receive until `until(id, data)` says so (True) or `limit` s pass (False)."""
        end = time.monotonic() + limit
        while time.monotonic() < end:
            self.bus.poll_hello()
            got = False
            while True:
                fr = self.bus.recv()
                if fr is None:
                    break
                got = True
                self.log.append((self.sync, fr[0], fr[1]))
                if until is not None and until(*fr):
                    return True
            self.bus.flush()
            if not got:
                time.sleep(0.0002)
        return False

    def send(self, can_id, data=b""):
        self.bus.send(can_id, bytes(data))

    def sdo(self, request):
        reply = []
        self.send(0x600 + NODE, request)
        if not self.pump(lambda i, d: i == 0x580 + NODE and reply.append(d) is None, 5.0):
            raise Failed(f"no SDO reply to {request.hex()}")
        return reply[0]

    def read(self, index, sub):
        r = self.sdo(bytes([0x40, index & 0xFF, index >> 8, sub, 0, 0, 0, 0]))
        if r[0] & 0xE0 != 0x40 or not r[0] & 0x02 or r[1:4] != bytes([index & 0xFF, index >> 8, sub]):
            raise Failed(f"read 0x{index:04X}:{sub}: reply {r.hex()}")
        size = 4 - ((r[0] >> 2) & 3) if r[0] & 1 else 4
        return int.from_bytes(r[4:4 + size], "little")

    def write(self, index, sub, value, size):
        cmd = 0x23 | ((4 - size) << 2)
        r = self.sdo(bytes([cmd, index & 0xFF, index >> 8, sub]) + value.to_bytes(size, "little") + bytes(4 - size))
        self.check(r == bytes([0x60, index & 0xFF, index >> 8, sub, 0, 0, 0, 0]),
                   f"write 0x{index:04X}:{sub} = 0x{value:X} confirmed (reply {r.hex()})")

    def read_string(self, index):
        r = self.sdo(bytes([0x40, index & 0xFF, index >> 8, 0, 0, 0, 0, 0]))
        if r[0] & 0xE3 != 0x41:
            raise Failed(f"0x{index:04X}: not a segmented upload ({r.hex()})")
        length, out, toggle = int.from_bytes(r[4:8], "little"), b"", 0
        while True:
            s = self.sdo(bytes([0x60 | (toggle << 4)]) + bytes(7))
            if s[0] & 0xE0 != 0 or (s[0] >> 4) & 1 != toggle:
                raise Failed(f"0x{index:04X}: bad segment {s.hex()}")
            out += s[1:8 - ((s[0] >> 1) & 7)]
            toggle ^= 1
            if s[0] & 1:
                break
        self.check(len(out) == length, f"0x{index:04X}: {length} bytes announced, {len(out)} came")
        return out

    def nmt(self, cmd):
        self.send(0x000, bytes([cmd, NODE]))

    def cycle(self, outputs=None, heartbeat=False):
        """RPDO1, the master's heartbeat, SYNC; the barrier read returns the outputs."""
        if heartbeat:
            self.send(0x700 + MASTER, bytes([0x05]))
        if outputs is not None:
            self.send(0x200 + NODE, bytes([outputs]))
        self.send(0x080)
        self.sync += 1
        return self.read(0x6200, 1)

    def frames(self, can_id, since=-10**9, until=10**9):
        return [(k, d) for k, i, d in self.log if i == can_id and since <= k <= until]


def near(k, want, slack=1):
    return want - slack <= k <= want + slack


def script(m):
    """The master's side; True when every check passed."""
    ok = m.pump(lambda i, d: i == 0x700 + NODE and d == b"\x00", 20.0)
    if not m.check(ok, "boot-up 0x714 [00]"):
        return
    dt = m.read(0x1000, 0)
    m.check(dt == 0x000F0191 and dt & 0xFFFF == 401, f"0x1000 = 0x{dt:08X} (CiA 401, digital in + out)")
    m.check(m.read(0x1018, 0) == 4, "0x1018 identity, 4 entries")
    m.check(m.read(0x6000, 0) == 2, "0x6000 sub 0 = 2 input groups")
    m.check([m.read(0x6000, 1), m.read(0x6000, 2)] == [0xFF, 0xFF], "inputs closed at power-on")
    m.check(m.read(0x6200, 0) == 1, "0x6200 sub 0 = 1 output group")
    name = m.read_string(0x1008)
    m.check(len(name) > 4 and all(32 <= c < 127 for c in name), f"0x1008 = {name!r}")
    before = len(m.frames(0x700 + NODE))
    m.nmt(0x82)
    ok = m.pump(lambda i, d: i == 0x700 + NODE and d == b"\x00", 5.0)
    m.check(ok and len(m.frames(0x700 + NODE)) > before, "NMT reset communication: boot-up again")

    # The master's writes (docs/can-backend.md, issue 25).
    m.write(0x1017, 0, 20, 2)
    m.write(0x1016, 1, (MASTER << 16) | 60, 4)
    m.write(0x1800, 1, 0x80000180 + NODE, 4)
    m.write(0x1A00, 0, 0, 1)
    m.write(0x1A00, 1, 0x60000108, 4)
    m.write(0x1A00, 2, 0x60000208, 4)
    m.write(0x1A00, 0, 2, 1)
    m.write(0x1800, 2, 254, 1)
    m.write(0x1800, 3, 0, 2)
    m.write(0x1800, 5, 100, 2)
    m.write(0x1800, 1, 0x180 + NODE, 4)
    m.write(0x1400, 1, 0x80000200 + NODE, 4)
    m.write(0x1600, 0, 0, 1)
    m.write(0x1600, 1, 0x62000108, 4)
    m.write(0x1600, 0, 1, 1)
    m.write(0x1400, 2, 1, 1)
    m.write(0x1400, 1, 0x200 + NODE, 4)
    for n in (2, 3, 4):
        m.write(0x1800 + n - 1, 1, 0x80000000 | (0x180 + 0x100 * (n - 1) + NODE), 4)
        m.write(0x1400 + n - 1, 1, 0x80000000 | (0x200 + 0x100 * (n - 1) + NODE), 4)

    m.cycle(heartbeat=True)             # SYNC 0: the clock runs on SYNCs from here
    m.nmt(0x01)
    got = []
    m.check(m.pump(lambda i, d: i == 0x180 + NODE and got.append(d) is None, 5.0) and got[0] == b"\xff\xff",
            f"TPDO1 at NMT start: {got[0].hex() if got else None}")
    out = 0
    for k in range(1, 441):
        if k == 5:
            # An RPDO is taken at the SYNC after it, not on reception.
            m.send(0x200 + NODE, bytes([0xA5]))
            m.check(m.read(0x6200, 1) == out, "RPDO1 not applied before the SYNC")
            m.send(0x080)
            m.sync += 1
            out = 0xA5
            m.check(m.read(0x6200, 1) == 0xA5, "RPDO1 applied at the SYNC")
            continue
        want = (k // 10) & 0x7F | 0x01
        got = m.cycle(want, heartbeat=k % 20 == 0)
        if got != want:
            m.check(False, f"SYNC {k}: outputs 0x{got:02X}, the RPDO before it said 0x{want:02X}")
            break
        out = want
    t1 = m.frames(0x180 + NODE, 1, 440)
    ks = [k for k, _ in t1]
    m.check(len(t1) == 5, f"TPDO1 5 times in SYNC 1..440: at {ks}")
    if len(t1) == 5:
        m.check(near(ks[0], 100) and near(ks[1], 200), f"event timer 100 ms: {ks[:2]}")
        m.check(ks[2] == 250 and t1[2][1] == b"\xff\xf7", f"line 2.3 opened at 0.25 s: SYNC {ks[2]} {t1[2][1].hex()}")
        m.check(ks[3] == 320 and t1[3][1] == b"\xff\xff", f"closed again at 0.32 s: SYNC {ks[3]} {t1[3][1].hex()}")
        m.check(near(ks[4], 420), f"100 ms after the change: SYNC {ks[4]}")
    hb = m.frames(0x700 + NODE, 1, 440)
    m.check(20 <= len(hb) <= 24 and all(d == b"\x05" for _, d in hb),
            f"heartbeat every 20 SYNCs, operational: {len(hb)} in 440, {set(d.hex() for _, d in hb)}")
    m.check(not m.frames(0x080 + NODE, 0, 440), "no EMCY while the master's heartbeat comes")

    # The master's heartbeat stops (its last at SYNC 440).
    dropped = None
    for k in range(441, 561):
        got = m.cycle(0x33)
        if dropped is None and got == 0:
            dropped = k
        elif dropped is not None and got != 0:
            m.check(False, f"SYNC {k}: outputs 0x{got:02X} while the master is lost")
            break
    m.check(dropped is not None and 499 <= dropped <= 502, f"outputs 0 at SYNC {dropped} (last heartbeat 440, 60 ms)")
    emcy = m.frames(0x080 + NODE, 441, 560)
    m.check(len(emcy) == 1 and emcy[0][1][:3] == b"\x30\x81\x11", f"one EMCY 0x8130: {[d.hex() for _, d in emcy]}")
    m.check(m.read(0x1001, 0) & 0x10 == 0x10, "error register: communication")
    got = m.cycle(0x33, heartbeat=True)
    emcy = m.frames(0x080 + NODE, 561, 561)
    m.check(len(emcy) == 1 and emcy[0][1] == bytes(8), f"heartbeat back: EMCY 0x0000: {[d.hex() for _, d in emcy]}")
    m.check(got == 0x33, f"heartbeat back: the cycle's RPDO applies (0x{got:02X})")

    # Leaving operational.
    m.nmt(0x80)
    m.check(m.read(0x6200, 1) == 0, "NMT pre-operational: outputs 0")
    last = m.sync
    for k in range(150):
        m.cycle(0x44, heartbeat=k % 20 == 0)
    m.check(not m.frames(0x180 + NODE, last + 1), "no TPDO1 in pre-operational")
    m.check(m.read(0x6200, 1) == 0, "no RPDO taken in pre-operational")


def run(kind, a):
    out = os.path.join(a.out, kind)
    os.makedirs(out, exist_ok=True)
    if a.bus:
        spec = a.bus
    else:
        bus_dir = os.path.join(out, "bus0")
        os.makedirs(bus_dir, exist_ok=True)
        for f in os.listdir(bus_dir):
            os.unlink(os.path.join(bus_dir, f))
        spec = "udp:" + bus_dir
    knobs = ["io-input@0.25:20:2.3", "io-input@0.32:20:2.3:1"]
    # --sync-idle 30: a stall of this process (a loaded machine) must not turn
    # the module's clock to the wall clock and lose the master's heartbeat.
    if kind == "sim":
        cmd = [a.drive_sim, "--config", a.config, "--bus", spec, "--io-module", "0:20:2:1",
               "--record-inputs", os.path.join(out, "rec.csv"), "--exit-after-idle", "60", "--sync-idle", "30"]
        for k in knobs:
            cmd += ["--fault", k]
    else:
        cmd = [a.python, os.path.join(HERE, "cia401_peer.py"), "--bus", spec, "--module", "0:20:2:1",
               "--out", os.path.join(out, "peer.json"), "--timeout", "120", "--sync-idle", "30"]
        for k in knobs:
            cmd += ["--fault", k]
    print(f"=== {kind}: {' '.join(cmd)}", flush=True)
    m = Master(spec, kind)
    err = open(os.path.join(out, "stderr.txt"), "w")
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
    try:
        script(m)
    except Failed as e:
        m.check(False, str(e))
    finally:
        p.send_signal(signal.SIGTERM)
        try:
            rc = p.wait(30)
        except subprocess.TimeoutExpired:
            p.kill()
            rc = p.wait()
        err.close()
        m.bus.close()
    m.check(rc == 0, f"exit status {rc}")
    if kind == "sim":
        rows = open(os.path.join(out, "rec-io.csv")).read().splitlines()
        causes = [r.split(",")[5] for r in rows[1:]]
        m.check(rows[0] == "t,clock,bus,node,outputs,cause", f"record header {rows[0]!r}")
        m.check(causes[0] == "power-on" and {"rpdo", "master-lost", "nmt"} <= set(causes), f"record causes {sorted(set(causes))}")
        lost = [r for r in rows[1:] if r.endswith(",master-lost")]
        m.check(len(lost) == 1 and ",0,20,0x00," in lost[0], f"record: {lost}")
    else:
        rec = json.load(open(os.path.join(out, "peer.json")))
        m.check(rec["ok"], f"peer saw no violation: {rec['violations']}")
        outs = rec["modules"]["0:20"]["outputs"]
        m.check([o for o in outs if o["cause"] == "master-lost"] and outs[-1]["cause"] == "nmt",
                f"peer record: {[o['cause'] for o in outs][-4:]}")
    if m.failures:
        print(f"--- {kind} stderr:\n" + open(os.path.join(out, "stderr.txt")).read(), flush=True)
    return m.failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--drive-sim", required=True)
    ap.add_argument("--config", required=True, help="stewartd's file for stewart-drive-sim (its [can] is replaced by --bus)")
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--out", required=True)
    ap.add_argument("--only", choices=("sim", "peer"))
    ap.add_argument("--bus", default="", help="one bus for master and module, e.g. socketcan:vcan0 (default: udp: per module)")
    a = ap.parse_args()
    failures = []
    for kind in ("sim", "peer"):
        if a.only in (None, kind):
            failures += [f"{kind}: {f}" for f in run(kind, a)]
    if failures:
        print("io_module_peers: FAIL:\n  " + "\n  ".join(failures))
        return 1
    print("io_module_peers: both modules pass the script")
    return 0


if __name__ == "__main__":
    sys.exit(main())
