#!/usr/bin/env python3
"""stewartd in Moog 6DOF2000E mode ([host] protocol = "moog") driven by a host
written here from the documented layout alone (big-endian: command
'>I6fI', status '>III6fI'; docs/host-protocol.md), on the sim backend, in
real time, through real sockets:
  1. ENGAGE: the machine state goes 1 idle -> 2 standby -> 3 engaged
     (within 20 s, what hosts wait);
  2. a 60 Hz NEW_POSITION stream in DOF mode (heave and surge about neutral,
     0.25 Hz, 40 mm): the status DOF feedback follows it (after the
     interpolation delay), within 5 mm at the end of a 1 s hold;
  3. a frame far outside the envelope (heave +1.6 m: Z 3.6 m, above the
     [limits] pose box's 3.3 m): the command-range bit
     0x0200 is set, the platform stays inside its soft leg limits (it is
     scaled toward neutral, the stream never stops); an unknown command word
     sets 0x0100 (invalid frame); RESET clears both;
  MDA: a sustained 2 m/s^2 forward specific force through the on-board
     washout: the platform surges forward at once, then pitches nose up
     toward -asin(0.5 x 2 / g) = -5.85 deg; the status says mode 0x40;
  4. DISABLE while engaged: an operator stop, shown as the E-stop bit 0x8000
     and machine state 9 (fault 2, SAFE_STOP), then 8 (fault 1: parked with
     the fault latched); RESET: 1 idle, the fault word 0;
  5. SIGTERM: stewartd parks and exits 1 (a fault was latched in the run: the
     stop), and its host summary counts what was rejected and scaled.
Wall clock: about 25 s (engage 3.75 s, park ~10 s); the watchdogs' timing
checks are relaxed (a busy CI machine is late now and then; they have tests
of their own).

  moog_host_test.py --stewartd BIN --platform TOML --out DIR
"""
import argparse
import os
import select
import shutil
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
import tomllib

CMD = struct.Struct(">I6fI")
STATUS = struct.Struct(">III6fI")
ENGAGE, PARK, DISABLE, RESET, DOF_MODE, MDA_MODE, NEW_POSITION = 180, 210, 220, 160, 170, 140, 130


class Host:
    """A Moog host: NEW_POSITION at 60 Hz from a sender thread, commands in
    between, every status reply kept."""

    def __init__(self, port):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.to = ("127.0.0.1", port)
        self.target = [0.0] * 6  # roll, pitch, heave, surge, yaw, lateral
        self.streaming = False
        self.status = None
        self.replies = 0
        self.lock = threading.Lock()
        self.stop = False
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def send(self, word, values=(0.0,) * 6):
        self.sock.sendto(CMD.pack(word, *values, 0), self.to)

    def run(self):
        next_t = time.monotonic()
        while not self.stop:
            now = time.monotonic()
            if now >= next_t:
                next_t += 1.0 / 60.0
                if self.streaming:
                    with self.lock:
                        v = list(self.target)
                    self.send(NEW_POSITION, v)
            r, _, _ = select.select([self.sock], [], [], max(0.0, min(0.005, next_t - time.monotonic())))
            if r:
                data, _ = self.sock.recvfrom(256)
                if len(data) == STATUS.size:
                    s = STATUS.unpack(data)
                    with self.lock:
                        self.status = {"faults": s[0], "io": s[1], "state": s[2] & 0x0F, "mode": s[2] & 0x60, "dof": s[3:9]}
                        self.replies += 1

    def latest(self):
        with self.lock:
            return dict(self.status) if self.status else None

    def wait(self, what, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            s = self.latest()
            if s and what(s):
                return s
            if not self.streaming:
                self.send(DOF_MODE)  # keep the replies coming (a base answers every datagram)
            time.sleep(0.05)
        return None


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--platform", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    with open(a.platform, "rb") as f:
        plat = tomllib.load(f)["platform"]
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    cfg = os.path.join(a.out, "stewartd.toml")
    with open(cfg, "w") as f:
        f.write(f"""platform_file = "{os.path.abspath(a.platform)}"
[backend]
type = "sim"
[loop]
rate_hz = 1000
[watchdog]
overrun_consecutive = 1000
overrun_max_periods = 1000.0
[motion]
engage_velocity = 0.4
engage_acceleration = 2.0
[host]
enable = true
protocol = "moog"
bind_address = "127.0.0.1"
port = {port}
allow = "127.0.0.1"
""")
    failures = []
    err = open(os.path.join(a.out, "stewartd.txt"), "w")
    p = subprocess.Popen([a.stewartd, "--config", cfg, "--speed", "1", "--no-status", "--log", os.path.join(a.out, "log.csv")],
                         stdout=err, stderr=subprocess.STDOUT)
    host = Host(port)
    try:
        s = host.wait(lambda s: s["state"] == 1, 15)
        if not s:
            failures.append("no status reply saying 1 idle within 15 s of the start")
        print(f"start: {s}")
        # 1. Engage.
        host.send(ENGAGE)
        s = host.wait(lambda s: s["state"] == 3, 20)
        if not s:
            failures.append("not engaged (machine state 3) within 20 s of ENGAGE")
        print(f"engaged: {s}")
        # 2. The stream: 0.25 Hz heave and surge, 40 mm, 4 s, then a 1 s hold.
        host.streaming = True
        t0 = time.monotonic()
        while time.monotonic() - t0 < 4.0:
            x = 0.04 * __import__("math").sin(2 * 3.141592653589793 * 0.25 * (time.monotonic() - t0))
            with host.lock:
                host.target = [0.0, 0.0, x, x, 0.0, 0.0]
            time.sleep(0.01)
        with host.lock:
            host.target = [0.0, 0.0, 0.03, -0.02, 0.0, 0.0]
        time.sleep(1.0)
        s = host.latest()
        err_mm = max(abs(s["dof"][2] - 0.03), abs(s["dof"][3] + 0.02)) * 1e3
        print(f"2. holding heave 30 mm, surge -20 mm: feedback heave {s['dof'][2] * 1e3:.1f} mm, surge {s['dof'][3] * 1e3:.1f} mm, "
              f"machine state {s['state']}, mode 0x{s['mode']:02X}")
        if err_mm > 5.0 or s["state"] != 3 or s["mode"] != 0x20:
            failures.append(f"2. the feedback is {err_mm:.1f} mm from the held setpoint (allowed 5), state {s['state']}, "
                            f"mode 0x{s['mode']:02X} (expected 3 engaged, 0x20 DOF)")
        # 3. Out of the envelope, then an unknown word, then RESET.
        with host.lock:
            host.target = [0.0, 0.0, 1.6, 0.0, 0.0, 0.0]
        s = host.wait(lambda s: s["faults"] & 0x0200, 2)
        if not s:
            failures.append("3. a frame 1.6 m up did not set the command-range bit 0x0200")
        time.sleep(2.0)
        s = host.latest()
        top = plat["poses"]["neutral"][2] + s["dof"][2]
        print(f"3. 1.6 m up: heave feedback {s['dof'][2] * 1e3:.1f} mm (Z {top:.3f} m), faults 0x{s['faults']:04X}, state {s['state']}")
        if s["state"] != 3:
            failures.append(f"3. the platform left ENGAGED on a frame outside the envelope (state {s['state']})")
        if not 1.0 < s["dof"][2] < 1.31:
            failures.append(f"3. heave {s['dof'][2]:.3f} m: not brought to the pose box's edge (Z <= 3.3 m) along the frame")
        with host.lock:
            host.target = [0.0] * 6
        host.sock.sendto(CMD.pack(999, 0, 0, 0, 0, 0, 0, 0), host.to)
        s = host.wait(lambda s: s["faults"] & 0x0100, 2)
        if not s:
            failures.append("3. an unknown command word did not set the invalid-frame bit 0x0100")
        host.send(RESET)
        s = host.wait(lambda s: s["faults"] == 0, 2)
        if not s:
            failures.append(f"3. RESET did not clear the fault word ({host.latest()})")
        # MDA: specific force and angular rate through the on-board washout.
        # A sustained 2 m/s^2 forward: the platform surges forward at once,
        # then tilts nose up (pitch toward -asin(0.5 x 2 / g) = -5.85 deg at
        # 3 deg/s) while the surge washes out.
        host.streaming = False
        time.sleep(0.05)
        host.send(MDA_MODE)
        with host.lock:
            host.target = [2.0, 0.0, 9.81, 0.0, 0.0, 0.0]  # words: f_x, f_y, f_z, p, q, r
        host.streaming = True
        t0 = time.monotonic()
        max_surge, pitch, mode = 0.0, 0.0, None
        while time.monotonic() - t0 < 3.0:
            st = host.latest()
            max_surge = max(max_surge, st["dof"][3])
            pitch, mode = st["dof"][1], st["mode"]
            time.sleep(0.02)
        print(f"MDA 2 m/s^2 forward for 3 s: surge up to {max_surge * 1e3:.1f} mm, pitch {pitch * 57.2958:.2f} deg, mode 0x{mode:02X}")
        if mode != 0x40 or max_surge < 0.01 or not -0.11 < pitch < -0.05:
            failures.append(f"MDA: surge up to {max_surge * 1e3:.1f} mm (> 10 expected), pitch {pitch * 57.2958:.2f} deg "
                            f"(-3..-6.3 expected), mode 0x{mode:02X} (0x40 expected)")
        host.streaming = False
        time.sleep(0.05)
        host.send(DOF_MODE)
        with host.lock:
            host.target = [0.0] * 6
        host.streaming = True
        time.sleep(1.5)
        # 4. DISABLE while engaged: an operator stop.
        host.send(DISABLE)
        s9 = host.wait(lambda s: s["state"] == 9, 3)
        if not s9 or not s9["faults"] & 0x8000:
            failures.append(f"4. DISABLE: no machine state 9 (fault 2) with the E-stop bit ({s9})")
        host.streaming = False
        s8 = host.wait(lambda s: s["state"] == 8, 30)
        if not s8 or not s8["faults"] & 0x8000:
            failures.append(f"4. after the safe stop: not machine state 8 (fault 1, parked) with 0x8000 ({s8})")
        print(f"4. DISABLE: {s9} -> {s8}")
        host.send(RESET)
        s = host.wait(lambda s: s["state"] == 1 and s["faults"] == 0, 3)
        if not s:
            failures.append(f"4. RESET after the stop: not 1 idle with no fault ({host.latest()})")
        print(f"   RESET: {s}; {host.replies} status replies in all")
    finally:
        host.stop = True
        p.send_signal(signal.SIGTERM)
        try:
            rc = p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            rc = p.wait()
            failures.append("stewartd did not exit within 30 s of SIGTERM")
        err.close()
    text = open(os.path.join(a.out, "stewartd.txt")).read()
    summary = [l for l in text.splitlines() if "moog 6DOF2000E" in l]
    print("\n".join(summary) or text[-2000:])
    if rc != 1:
        failures.append(f"5. stewartd exit {rc} after SIGTERM, expected 1 (a fault was latched in the run)")
    if not summary or "unknown-command-word 1" not in summary[0] or " 0 scaled" in summary[0]:
        failures.append("5. the host summary does not count the unknown command word and the scaled setpoints")
    for f in failures:
        print("FAIL: " + f)
    print("moog host: " + ("ok" if not failures else f"{len(failures)} check(s) failed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
