#!/usr/bin/env python3
"""stewartd on the CAN backend with a [safety] GPIO line that cannot be had:
the start stops before a drive is touched. stewart-drive-sim plays the six
drives on two user-space buses, and a `stewart-can dump` listens on each.

  missing-chip  input 2 "gate" on gpiochip-stewart-missing (no such chip;
                this machine has no GPIO chip at all), beside input 1 on a
                drive's 0x60FD: exit 2, one line naming the configuration
                file, the line's number, name and source, the chip and the
                errno text, and "nothing was enabled";
  not-a-chip    output 1 "ready" on /dev/null (a file, not a GPIO chip):
                the same, "it is not a GPIO chip's character device";
  control       the same configuration without the GPIO line: stewartd
                boots the drives and runs (exit 0), and the dumps hear the
                master (so their silence in the two rows above means
                something).

In the two refused rows neither bus carries a single frame of the master
(NMT, SYNC, SDO request, RPDO, its heartbeat): nothing was booted, nothing
enabled. A build without libgpiod (--gpio OFF) refuses the line saying so.

  gpio_refused_test.py --stewartd BIN --drive-sim BIN --stewart-can BIN --base-config TOML --trajectory CSV --out DIR
      [--gpio ON|OFF]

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

MASTER_NODE = 127  # stewartd-can-udp.toml's master_node


def master_frame(can_id):
    """A frame only the master sends."""
    return (can_id in (0x000, 0x080, 0x700 + MASTER_NODE) or 0x601 <= can_id <= 0x67F
            or 0x200 <= can_id <= 0x57F)


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--drive-sim", required=True)
    ap.add_argument("--stewart-can", required=True)
    ap.add_argument("--base-config", required=True)
    ap.add_argument("--trajectory", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--gpio", default="ON", help="the build's STEWART_WITH_GPIO")
    a = ap.parse_args(argv)
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    base = os.path.abspath(a.base_config)
    text, buses = on_udp_buses(base, a.out)
    if text is None:
        print(f"FAIL: {base}: no [can] buses line to move into {a.out}")
        return 1
    # The drive simulator gets the buses and drives only.
    sim_cfg = os.path.join(a.out, "drive-sim.toml")
    with open(sim_cfg, "w") as f:
        f.write(text)

    estop = '[safety.inputs.estop]\nrole = "estop_chain"\nsource = "drive"\nleg = 1\nbit = 31\n'
    rows = {
        "missing-chip": (estop + '[safety.inputs.gate]\nrole = "interlock"\nsource = "gpio"\n'
                         'chip = "gpiochip-stewart-missing"\nline = 3\n',
                         'input 2 "gate" (GPIO gpiochip-stewart-missing line 3): ',
                         'cannot open GPIO chip "gpiochip-stewart-missing": No such file or directory (errno 2); no such chip'),
        "not-a-chip": (estop + '[safety.outputs.ready]\nrole = "ready"\nsource = "gpio"\nchip = "/dev/null"\nline = 0\n',
                       'output 1 "ready" (GPIO /dev/null line 0): ',
                       'cannot open GPIO chip "/dev/null": Inappropriate ioctl for device (errno 25); '
                       "it is not a GPIO chip's character device"),
        "control": (estop, None, None),
    }

    failures = []
    procs = []
    sim_path = os.path.join(a.out, "drive-sim.txt")
    sim_log = open(sim_path, "w")
    sim = subprocess.Popen([a.drive_sim, "--config", sim_cfg, "--exit-after-idle", "60"], stdout=sim_log, stderr=subprocess.STDOUT)
    procs.append(sim)
    try:
        deadline = time.monotonic() + 30  # a bound for a hung start, not a timing claim
        while "ready:" not in open(sim_path).read():
            if sim.poll() is not None or time.monotonic() > deadline:
                print(open(sim_path).read())
                return 1
            time.sleep(0.05)

        for name, (safety, where, why) in rows.items():
            cfg = os.path.join(a.out, f"{name}.toml")
            with open(cfg, "w") as f:
                f.write(text + "\n[safety]\n" + safety)
            dumps = []
            for b, bus in enumerate(buses):
                before = len([x for x in os.listdir(bus) if x.endswith(".sock")])
                path = os.path.join(a.out, f"{name}-dump{b}.txt")
                p = subprocess.Popen([a.stewart_can, "dump", "udp:" + bus], stdout=open(path, "w"), stderr=subprocess.STDOUT)
                procs.append(p)
                dumps.append((p, path))
                deadline = time.monotonic() + 30
                while (len([x for x in os.listdir(bus) if x.endswith(".sock")]) == before and p.poll() is None
                       and time.monotonic() < deadline):
                    time.sleep(0.01)  # until it is on the bus
            r = subprocess.run([a.stewartd, "--config", cfg, "--trajectory", os.path.abspath(a.trajectory), "--duration", "0.3",
                                "--no-status"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
            with open(os.path.join(a.out, f"{name}-stewartd.txt"), "w") as f:
                f.write(r.stdout + r.stderr)
            time.sleep(0.3)  # the dumps print what was on the bus until now
            heard = []
            for p, path in dumps:
                p.terminate()
                p.wait(timeout=10)
                for line in open(path):
                    m = re.search(r"\s\S+\s([0-9A-Fa-f]{3})#", line)
                    if m and master_frame(int(m.group(1), 16)):
                        heard.append(line.strip())
            print(f"=== {name}: exit {r.returncode}, {len(heard)} frame(s) of the master on the buses")
            if where is None:
                if r.returncode != 0 or "6 drives booted" not in r.stderr:
                    failures.append(f"{name}: exit {r.returncode}, wanted 0 with the drives booted: {r.stderr.strip()[-400:]}")
                if not heard:
                    failures.append(f"{name}: the dumps heard no frame of the master although it booted the drives")
                continue
            if a.gpio.upper() in ("OFF", "0", "FALSE", "NO"):
                why = "this build has no libgpiod (STEWART_WITH_GPIO=OFF)"
            want = f"stewartd: [safety] in {cfg}: {where}{why}"
            lines = [x for x in r.stderr.splitlines() if x.startswith("stewartd: [safety]")]
            print("\n".join(lines))
            if r.returncode != 2:
                failures.append(f"{name}: exit {r.returncode}, wanted 2")
            if len(lines) != 1 or not lines[0].startswith(want) or not lines[0].endswith("; nothing was enabled"):
                failures.append(f"{name}: wanted one line starting {want!r} and ending '; nothing was enabled', got {lines}")
            if "drives booted" in r.stderr:
                failures.append(f"{name}: the drives were booted before the GPIO line was refused")
            if heard:
                failures.append(f"{name}: the master sent {len(heard)} frame(s), the first {heard[0]!r}")
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        sim_log.close()
    for f in failures:
        print("FAIL: " + f)
    print("gpio refused: " + ("ok" if not failures else f"{len(failures)} check(s) failed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
