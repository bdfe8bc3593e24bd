#!/usr/bin/env python3
"""stewartd driven by a hobby host's output string ([host] protocol
"string", [host.string]), on the sim backend, in real time, through real
sockets and a real pseudo-terminal:

  A. UDP, engage = "first-frame": `stewartctl --protocol string stream
     paper` (SimTools' default binary frame <255><255><Axis1a>..<Axis6a>
     <10><13>, 16 bits per axis, DOFs about neutral) at 60 Hz. Its first
     frame engages the base; the platform tracks the paper trajectory
     (max|dq| while tracking < 3 mm); when the stream stops the base holds
     and parks on its own (reference_park_after); the states are PARKED,
     ENGAGING, ENGAGED, PARKING, PARKED. Hostile datagrams meanwhile
     (garbage, cut frames, oversized, a source outside the allow list) are
     each rejected and counted by reason, and the tracking holds.
  B. A serial port (a pty; this script is the host, its encoder written
     from the documented format alone): decimal text "X<Axis1a>,Y<Axis2a>,
     Z<Axis3a>\\n", 10 bits, three axes driving surge, sway and heave, and
     engage = "operator": [host] protocol = ["stewart", "string"]. Frames
     alone do not engage; `stewartctl command engage` (the stewart
     protocol) does, the platform follows the string's heave (a 30 mm hold
     within 3 mm); a `stewartctl stream` on the stewart protocol meanwhile
     is rejected and counted (one protocol drives at a time); garbage on
     the line is counted and the stream goes on; `stewartctl command park`
     parks it.
  C. `stewartctl --protocol string stream --device PTY` writes the frames
     to a serial port: this script reads them back and checks every one
     decodes, in range, at the rate asked.

Wall clock: about 45 s (two engages and parks, a 13 s trajectory). The
watchdogs' timing checks are relaxed (a busy CI machine is late now and
then; they have tests of their own).

  string_host_test.py --stewartd BIN --stewartctl BIN --platform TOML --out DIR
"""
import argparse
import csv
import os
import pty
import re
import select
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import tomllib
import tty

COMMON = """platform_file = "{platform}"
[backend]
type = "sim"
[watchdog]
overrun_consecutive = 1000
overrun_max_periods = 1000.0
[motion]
engage_velocity = 0.4
engage_acceleration = 2.0
"""


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def states(log_path):
    """The states the log went through. The first cycle always enters PARKED
    (from BOOT) before it takes commands: a first row (t = 0) already ENGAGING
    took an engage received before the loop started, parked first."""
    out = []
    with open(log_path, newline="") as f:
        for row in csv.DictReader(f):
            if not out and row.get("t") == "0" and row.get("state") == "ENGAGING":
                out.append("PARKED")
            if row.get("state") and (not out or out[-1] != row["state"]):
                out.append(row["state"])
    return out


def start(stewartd, cfg, out, name):
    err = open(os.path.join(out, name + ".txt"), "w")
    p = subprocess.Popen([stewartd, "--config", cfg, "--speed", "1", "--no-status", "--log", os.path.join(out, name + ".csv")],
                         stdout=err, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        if "listening on" in open(os.path.join(out, name + ".txt")).read() or p.poll() is not None:
            break
        time.sleep(0.05)
    return p, err


def stop(p, err, failures, want_rc=0):
    p.send_signal(signal.SIGTERM)
    try:
        rc = p.wait(timeout=40)
    except subprocess.TimeoutExpired:
        p.kill()
        rc = p.wait()
        failures.append("stewartd did not exit within 40 s of SIGTERM")
    err.close()
    if rc != want_rc:
        failures.append(f"stewartd exit {rc}, expected {want_rc}")
    return rc


def ctl(stewartctl, cfg, *args, timeout=120):
    r = subprocess.run([stewartctl, "--config", cfg, *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=timeout)
    print(f"$ stewartctl {' '.join(args)}: exit {r.returncode}\n{r.stdout}", end="")
    return r


def part_a(a, failures):
    port = free_port()
    cfg = os.path.join(a.out, "a.toml")
    with open(cfg, "w") as f:
        f.write(COMMON.format(platform=os.path.abspath(a.platform)) + f"""[host]
enable = true
protocol = "string"
bind_address = "127.0.0.1"
port = {port}
allow = "127.0.0.1"
[host.string]
format = "<255><255><Axis1a><Axis2a><Axis3a><Axis4a><Axis5a><Axis6a><10><13>"
engage = "first-frame"
""")
    p, err = start(a.stewartd, cfg, a.out, "a")
    hostile = {"no-frame": 0, "source-not-allowed": 0}

    def flood():
        # During the stream: datagrams without a whole frame (garbage, a cut
        # frame, a frame with a wrong terminator, oversized) and whole frames
        # from a source outside the allow list; each rejected and counted.
        time.sleep(5.0)
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        other = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        other.bind(("127.0.0.2", 0))
        good = bytes([255, 255] + [128, 0] * 6 + [10, 13])
        bad = [b"", b"\x00" * 7, good[:-1], good[:-1] + b"x", good[2:], bytes(range(256)) * 8]
        for k in range(120):
            s.sendto(bad[k % len(bad)], ("127.0.0.1", port))
            hostile["no-frame"] += 1
            if k % 4 == 0:
                other.sendto(good, ("127.0.0.1", port))
                hostile["source-not-allowed"] += 1
            time.sleep(0.01)

    flooder = threading.Thread(target=flood, daemon=True)
    flooder.start()
    try:
        # The first pose held 3 s: the engage (about 2 s) ends there.
        r = ctl(a.stewartctl, cfg, "--protocol", "string", "stream", "paper", "--hold-start", "3", "--hold-end", "0.5")
        flooder.join()
        if r.returncode != 0 or not re.search(r"sent \d+ output-string frames of paper at 60 Hz", r.stdout):
            failures.append(f"A. stewartctl --protocol string stream paper: exit {r.returncode}")
        # The stream stopped: hold after reference_timeout, park after
        # reference_park_after (2 s), about 3 s of parking.
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and states(os.path.join(a.out, "a.csv"))[-1:] != ["PARKED"]:
            time.sleep(0.2)
    finally:
        stop(p, err, failures)
    text = open(os.path.join(a.out, "a.txt")).read()
    seen = states(os.path.join(a.out, "a.csv"))
    print(f"A. states {seen}")
    for line in text.splitlines():
        if "output string" in line or "PARKED after" in line or "listening on" in line:
            print("   " + line)
    if seen != ["PARKED", "ENGAGING", "ENGAGED", "PARKING", "PARKED"]:
        failures.append(f"A. states {seen}, expected PARKED ENGAGING ENGAGED PARKING PARKED (the first frame engages, the "
                        "stream's end parks)")
    m = re.search(r"max\|dq\| while tracking ([0-9.]+) mm", text)
    if not m or float(m.group(1)) >= 3.0:
        failures.append(f"A. max|dq| while tracking {m.group(1) if m else '?'} mm, expected < 3")
    m = re.search(r"no-frame (\d+), source-not-allowed (\d+)", text)
    if not m or int(m.group(1)) != hostile["no-frame"] or int(m.group(2)) != hostile["source-not-allowed"]:
        failures.append(f"A. hostile datagrams: sent {hostile}, stewartd counted " + (m.group(0) if m else "nothing"))
    m = re.search(r"accepted (\d+) frames \(\d+ scaled into the envelope, (\d+) engaging a stream\)", text)
    if not m or int(m.group(1)) < 700 or int(m.group(2)) != 1:
        failures.append("A. the host summary does not count the frames (>= 700) and one engaging stream: " +
                        (m.group(0) if m else "no summary"))


class SerialHost:
    """A decimal output-string host on a pty master: X<surge>,Y<sway>,Z<heave>\\n
    at 60 Hz, 10 bits, each axis from its min (0) to its max (1023)."""

    def __init__(self, fd, lo, hi):
        self.fd, self.lo, self.hi = fd, lo, hi
        self.target = [0.0, 0.0, 0.0]
        self.garbage = b""
        self.frames = 0
        self.stop = False
        self.lock = threading.Lock()
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def frame(self, v):
        raw = [max(0, min(1023, round((x - self.lo[k]) / (self.hi[k] - self.lo[k]) * 1023))) for k, x in enumerate(v)]
        return f"X{raw[0]},Y{raw[1]},Z{raw[2]}\n".encode()

    def run(self):
        next_t = time.monotonic()
        while not self.stop:
            next_t += 1.0 / 60.0
            with self.lock:
                data = self.garbage + self.frame(self.target)
                self.garbage = b""
            os.write(self.fd, data)
            self.frames += 1
            # What the far end sends back (nothing is expected) is drained.
            while select.select([self.fd], [], [], 0)[0]:
                os.read(self.fd, 4096)
            time.sleep(max(0.0, next_t - time.monotonic()))


def part_b(a, failures, plat):
    port, sport = free_port(), free_port()
    master, slave = pty.openpty()
    tty.setraw(master)
    device = os.ttyname(slave)
    cfg = os.path.join(a.out, "b.toml")
    lo, hi = [-0.1, -0.1, -0.2], [0.1, 0.1, 0.2]
    with open(cfg, "w") as f:
        f.write(COMMON.format(platform=os.path.abspath(a.platform)) + f"""[host]
enable = true
protocol = ["stewart", "string"]
bind_address = "127.0.0.1"
port = {port}
telemetry_reply = true
[host.string]
format = "X<Axis1a>,Y<Axis2a>,Z<Axis3a><10>"
encoding = "decimal"
bits = 10
transport = "serial"
device = "{device}"
axes = ["surge", "sway", "heave", "none", "none", "none"]
min = [-0.1, -0.1, -0.2, 0, 0, 0]
max = [0.1, 0.1, 0.2, 0, 0, 0]
engage = "operator"
""")
    p, err = start(a.stewartd, cfg, a.out, "b")
    host = SerialHost(master, lo, hi)
    try:
        with host.lock:
            host.target = [0.0, 0.0, 0.03]
        time.sleep(1.5)
        seen = states(os.path.join(a.out, "b.csv"))
        if seen != ["PARKED"]:
            failures.append(f"B. frames alone moved the base out of PARKED ({seen}) with engage = \"operator\"")
        r = ctl(a.stewartctl, cfg, "command", "engage")
        if r.returncode != 0:
            failures.append(f"B. stewartctl command engage: exit {r.returncode}")
        # A stream on the stewart protocol while the string drives: rejected.
        r = ctl(a.stewartctl, cfg, "stream", "demo", "--rate", "60", "--hold-end", "0")
        with host.lock:
            host.garbage = b"\x00\xffnoise\nX12,Yoops\n"  # bytes between frames, and a frame broken off
        time.sleep(1.0)
        with open(os.path.join(a.out, "b.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        z = float(rows[-1]["Z"]) - plat["poses"]["neutral"][2]
        x = float(rows[-1]["X"]) - plat["poses"]["neutral"][0]
        print(f"B. holding heave 30 mm from the serial host: Z - neutral {z * 1e3:.1f} mm, X {x * 1e3:.1f} mm, "
              f"state {rows[-1]['state']}")
        if rows[-1]["state"] != "ENGAGED" or abs(z - 0.03) > 0.003 or abs(x) > 0.003:
            failures.append(f"B. the platform is not holding the string's heave of 30 mm within 3 mm (heave {z * 1e3:.1f} mm, "
                            f"surge {x * 1e3:.1f} mm, state {rows[-1]['state']})")
        r = ctl(a.stewartctl, cfg, "command", "park")
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and states(os.path.join(a.out, "b.csv"))[-1:] != ["PARKED"]:
            time.sleep(0.2)
    finally:
        host.stop = True
        host.thread.join(timeout=2)
        stop(p, err, failures)
        os.close(master)
        os.close(slave)
    text = open(os.path.join(a.out, "b.txt")).read()
    seen = states(os.path.join(a.out, "b.csv"))
    print(f"B. states {seen}; the host wrote {host.frames} frames")
    for line in text.splitlines():
        if "host:" in line:
            print("   " + line)
    if seen != ["PARKED", "ENGAGING", "ENGAGED", "PARKING", "PARKED"]:
        failures.append(f"B. states {seen}, expected PARKED ENGAGING ENGAGED PARKING PARKED")
    m = re.search(r"serial \S+ at 115200 Bd \(string\)", text)
    if not m:
        failures.append("B. stewartd does not say it listens on the serial port")
    m = re.search(r"output string \(decimal, 10 bit, no auth\); received \d+ bytes, accepted (\d+) frames.*?rejected (\d+) "
                  r"\(partial (\d+).*?; (\d+) setpoints rejected while another protocol drove", text)
    if not m or int(m.group(1)) < 200 or int(m.group(3)) < 1:
        failures.append("B. the string summary does not count the frames (>= 200) and the garbage (>= 1 partial): " +
                        (m.group(0) if m else "no summary"))
    m = re.search(r"auth off; received \d+, accepted (\d+) setpoints.*?; (\d+) setpoints rejected while another protocol drove",
                  text)
    if not m or int(m.group(2)) < 100:
        failures.append("B. the stewart protocol's stream while the string drove was not rejected and counted (>= 100): " +
                        (m.group(0) if m else "no summary"))


def part_c(a, failures):
    master, slave = pty.openpty()
    tty.setraw(master)
    device = os.ttyname(slave)
    cfg = os.path.join(a.out, "c.toml")
    with open(cfg, "w") as f:
        f.write(COMMON.format(platform=os.path.abspath(a.platform)) + f"""[host]
protocol = ["stewart", "string"]
[host.string]
format = "<255><Axis1a><Axis2a><Axis3a><Axis4a><Axis5a><Axis6a><13>"
bits = 8
axes = ["leg1", "leg2", "leg3", "leg4", "leg5", "leg6"]
port = {free_port()}
""")
    got = bytearray()
    done = threading.Event()

    def reader():
        while not done.is_set():
            if select.select([master], [], [], 0.1)[0]:
                try:
                    got.extend(os.read(master, 4096))
                except OSError:
                    break

    t = threading.Thread(target=reader, daemon=True)
    t.start()
    r = ctl(a.stewartctl, cfg, "--protocol", "string", "stream", "demo", "--device", device, "--rate", "100", "--hold-end", "0")
    time.sleep(0.3)
    done.set()
    t.join()
    os.close(master)
    os.close(slave)
    frames = [got[i:i + 8] for i in range(0, len(got) - 7) if got[i] == 255 and got[i + 7] == 13]
    m = re.search(r"sent (\d+) output-string frames", r.stdout)
    sent = int(m.group(1)) if m else -1
    mid = [f for f in frames if all(1 <= b <= 254 for b in f[1:7])]
    print(f"C. stewartctl wrote {len(got)} bytes to {device}: {len(frames)} frames (stewartctl: {sent}), {len(mid)} inside "
          f"the leg range")
    if r.returncode != 0 or sent < 100 or len(frames) != sent or len(got) != 8 * sent or len(mid) < sent * 0.9:
        failures.append(f"C. stewartctl --device: exit {r.returncode}, {sent} frames sent, {len(frames)} read back of "
                        f"{len(got)} bytes, {len(mid)} with legs inside their range")


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--stewartctl", required=True)
    ap.add_argument("--platform", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    with open(a.platform, "rb") as f:
        plat = tomllib.load(f)["platform"]
    failures = []
    part_a(a, failures)
    part_b(a, failures, plat)
    part_c(a, failures)
    for f in failures:
        print("FAIL: " + f)
    print("string host: " + ("ok" if not failures else f"{len(failures)} check(s) failed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
