#!/usr/bin/env python3
"""stewartctl --protocol moog as the host of stewartd in Moog mode, both real
programs on loopback in real time: `mda runway` engages, streams the take-off
roll (2.5 m/s^2 forward with bumps) in MDA mode at 60 Hz through stewartd's
on-board washout, parks; then `status` and `command stop` / `command reset`
(DISABLE shows as machine state 8/9 with the E-stop bit, RESET brings idle).
Checks each exit code and what stewartctl printed: the surge and pitch the
washout gave (stewart-washout's figures for the same manoeuvre: 90.5 mm,
7.3 deg), the final idle. Wall clock: ~25 s.

  moog_stewartctl_test.py --stewartd BIN --stewartctl BIN --platform TOML --out DIR
"""
import argparse
import os
import re
import shutil
import signal
import socket
import subprocess
import sys


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--stewartctl", required=True)
    ap.add_argument("--platform", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    cfg = os.path.join(a.out, "stewartd.toml")
    with open(cfg, "w") as f:
        f.write(f"""platform_file = "{os.path.abspath(a.platform)}"
[backend]
type = "sim"
[watchdog]
overrun_consecutive = 1000
overrun_max_periods = 1000.0
[host]
enable = true
protocol = "moog"
bind_address = "127.0.0.1"
port = {port}
allow = "127.0.0.1"
""")
    log = open(os.path.join(a.out, "stewartd.txt"), "w")
    d = subprocess.Popen([a.stewartd, "--config", cfg, "--speed", "1", "--no-status"], stdout=log, stderr=subprocess.STDOUT)
    failures = []

    def ctl(*args, timeout=120):
        r = subprocess.run([a.stewartctl, "--config", cfg, "--protocol", "moog", *args], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, timeout=timeout)
        print(f"$ stewartctl --protocol moog {' '.join(args)}: exit {r.returncode}\n{r.stdout}")
        return r

    try:
        import time
        time.sleep(0.5)
        r = ctl("mda", "runway")
        m = re.search(r"surge up to ([0-9.]+) mm, pitch up to ([0-9.]+) deg", r.stdout)
        if r.returncode != 0 or not m:
            failures.append(f"mda runway: exit {r.returncode}")
        elif not (80.0 < float(m.group(1)) < 100.0 and 6.5 < float(m.group(2)) < 8.0):
            failures.append(f"mda runway: surge {m.group(1)} mm, pitch {m.group(2)} deg; the washout gives 90.5 mm, 7.3 deg")
        if "machine state 1 (idle)" not in r.stdout.splitlines()[-1]:
            failures.append("mda runway: not idle at the end")
        r = ctl("status")
        if r.returncode != 0 or "machine state 1 (idle)" not in r.stdout:
            failures.append(f"status: exit {r.returncode}, expected idle")
        r = ctl("command", "engage")
        time.sleep(1.0)
        r = ctl("command", "stop")
        if r.returncode != 0 or "sent DISABLE" not in r.stdout:
            failures.append(f"command stop: exit {r.returncode}")
        time.sleep(0.3)
        r = ctl("status")
        if not re.search(r"machine state (8|9) \(fault [12]\), mode 0x20, faults 0x8000", r.stdout):
            failures.append("after stop: no fault state with the E-stop bit 0x8000")
        for _ in range(60):
            r = ctl("status")
            if "machine state 8" in r.stdout:
                break
            time.sleep(0.5)
        r = ctl("command", "reset")
        time.sleep(0.3)
        r = ctl("status")
        if "machine state 1 (idle)" not in r.stdout or "faults 0x0000" not in r.stdout:
            failures.append("after reset: not idle with no fault")
    finally:
        d.send_signal(signal.SIGTERM)
        try:
            d.wait(timeout=30)
        except subprocess.TimeoutExpired:
            d.kill()
            failures.append("stewartd did not exit on SIGTERM")
        log.close()
    print(open(os.path.join(a.out, "stewartd.txt")).read()[-1500:])
    for f in failures:
        print("FAIL: " + f)
    print("stewartctl moog: " + ("ok" if not failures else f"{len(failures)} check(s) failed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
