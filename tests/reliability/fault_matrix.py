#!/usr/bin/env python3
"""The fault-injection matrix: every fault stewartd must survive, in each
state where it can occur, on the sim backend and on the CAN backend over the
user-space bus (stewart-drive-sim as the six drives), each run through the
real programs. Prints one table and asserts every row.

  fault_matrix.py --stewartd BIN --drive-sim BIN --stewartctl BIN --platform TOML --out DIR
                  [--backend sim|can|both] [--only SUBSTRING] [--jobs N] [--list] [--keep-logs]

A row is one run: the paper trajectory (scripted: engage, track, park), or a
host link for the PARKED rows and the setpoint-stream rows; one fault
injected at a loop time chosen to fall in the row's state (stewartd
--inject, stewart-drive-sim --fault, stewartctl, or a bad trajectory file).
From stewartd's CSV log (every cycle) the row measures:
  state        the state of the first record with the fault latched, or at
               the injection for faults that latch nothing
  reaction     the fault latched (kind, leg), the states that followed, exit code
  to rest      from the fault to the first 50 ms in which no leg moves faster
               than 2 mm/s (position differences); "-" if the platform did not stop
  to end       from the fault to the end of the run (PARKED, or FAULT_HOLD at rest)
  sync         worst |eps_i| = |dq_i - dq_(i+1)| (the synchronisation error)
               from the fault to the end of the run
  |dq|         worst leg tracking error |dq_i| over the same span
  moved        the largest excursion of a leg from where the fault found it
               (a park with late brakes: of a leg while they closed)
  log          contiguous sequence numbers, footer with 0 dropped
  drives       what the drives received, cycle by cycle (the sim backend's
               record, stewartd --drive-record; stewart-drive-sim
               --record-inputs on CAN): the requests each leg got in order
               (disable, enable, quick stop, fault reset), and the HAL's
               output contract (hal/actuators.hpp): no cycle in which an
               enabled drive in torque got no command or zero force
and asserts the row's expectation: the state, the fault and its leg, the
states in order, the exit code, a complete log, every leg inside its soft
limits, and the bounds on the time to rest, the sync error and |dq|.
Writes DIR/matrix.txt (the table) and DIR/<row>/ (configs, program outputs, and
the CSV log of a row that failed; --keep-logs keeps every row's, ~30 MB each).
Exit 0 when every row holds, 1 otherwise.
"""
import argparse
import atexit
import concurrent.futures
import csv
import itertools
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from dataclasses import dataclass, field

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "can_loop"))
import closed_loop  # noqa: E402  (can_config, log_complete: the CAN loop's own helpers)

# Loop times at which the scripted paper run is in each state (1 kHz, sim
# and CAN alike): ENGAGING 0-3.75 s, ENGAGED 3.75-23.1 s (fastest, ~0.55 m/s
# per leg, 0.38 m/s at 13.2-14.1 s), PARKING 23.1-45.6 s (0.07 m/s at 30 s). Each row checks that its fault
# did land in the state it names.
T = {"ENGAGING": 2.0, "ENGAGED": 13.6, "PARKING": 30.0, "PARKED": 1.0}
# |dq| allowed where a fault is ridden through. The CAN rows run two buses of
# three drives at 1 kHz with the velocity estimated from positions: that loop
# tracks the paper trajectory within 2.45 mm with no fault at all (the sim
# rows, measured velocity: 1.45 mm), so it gets 3 mm.
RIDE_DQ = {"sim": 2.0, "can": 3.0}
REST_SPEED = 0.002   # [m/s]
REST_WINDOW = 0.05   # [s]
# FAULT_HOLD: each drive stops its own leg (quick stop, slowing at the
# quick stop deceleration, 20 m/s^2: [sim.drive] / [can.drive]
# quick_stop_deceleration), so the legs do not stop together; bound on the
# synchronisation error that leaves [mm].
# Measured at full speed (0.38 m/s per leg): 2 mm after a drive fault, 3-4 mm
# after stale feedback or a 10 ms dropout, once 8 mm after a heartbeat loss
# in PARKING (the quick stop holds the force of that instant); the drives'
# hold stops a leg within ~v/w = 0.38 m/s / 75 s^-1 = 5 mm.
HOLD_SYNC = 15.0
PARKED_MOVE = 1e-4   # [m] a fault while parked moves no leg more than this
# The brake rows: the brakes close BRAKE after a drive lets go. A drive that
# faults at full speed leaves its leg free that long; the other five stop on
# their quick-stop ramps (20 m/s^2, 5-6.7 mm) and hold the platform, and the
# faulted leg travels (measured, 1 kHz) 8.0 mm (CAN 8.4 mm) with the late
# brake against 1.4 mm with one that closes at once; allowed BRAKE_MOVED.
BRAKE = 0.1          # [s]
BRAKE_MOVED = 12.0   # [mm]


@dataclass
class Row:
    key: str                  # short id, the folder name
    fault: str                # the table's fault column
    state: str                # where the fault lands
    backend: str              # sim | can
    inject: list = field(default_factory=list)       # stewartd --inject
    drive_faults: list = field(default_factory=list)  # stewart-drive-sim --fault
    mode: str = "scripted"    # scripted | parked | stream-timeout | stream-outside | bad-trajectory | n/a
    note: str = ""            # n/a rows: why
    # Expectation
    fault_kind: str = ""      # "" = no fault may latch
    fault_leg: int = 0        # 1..6, 0 = any / none
    path: list = field(default_factory=list)  # states that follow, in order (a subsequence of the log's)
    end: str = "PARKED"       # state of the last record
    exit: int = 0
    rest_max: float = -1.0    # [s] the platform is at rest within this time of the fault (-1: not checked)
    sync_max: float = -1.0    # [mm] worst |eps| from the fault on (-1: not checked)
    dq_max: float = -1.0      # [mm] worst |dq| from the fault on (-1: not checked)
    stops: bool = True        # the reaction brings the platform to rest (else: rides through)
    moved_max: float = -1.0   # [mm] largest excursion of a leg from where the fault found it (-1: not checked)
    # [s] the drives' holding brakes close this long after a drive lets go
    # ([sim.drive] brake_engage_delay for the plant, [can.drive]
    # brake_engage_ms for the master): a disabled drive holds its leg
    # meanwhile, a faulted one leaves it free.
    brake: float = 0.0
    config: str = ""          # added to the row's stewartd.toml
    beyond_limits: bool = False  # the legs' readings leave the soft limits on purpose (not checked)
    refused: str = ""         # the scripted engage must be refused with this reason
    sim_args: list = field(default_factory=list)  # more stewart-drive-sim arguments (CAN rows)
    at: float = 0.0           # injection time (filled in)
    # [m] how far a leg may move while parked, from the fault until the
    # platform leaves PARKED (the brake test's rows: its travel against the
    # brakes, BRAKE_TEST counted as parked)
    parked_move: float = PARKED_MOVE


def rows():
    out = []

    def add(backend, key, fault, state, at=None, **kw):
        r = Row(key=f"{backend}-{key}-{state.lower()}", fault=fault, state=state, backend=backend, **kw)
        r.at = T.get(state, 0.0) if at is None else at
        out.append(r)

    for b in ("sim", "can"):
        can = b == "can"
        # Faults of a drive or of its feedback: the legs are no longer all
        # controllable, the drives hold on their own (quick stop), FAULT_HOLD.
        for st in ("PARKED", "ENGAGING", "ENGAGED", "PARKING"):
            t = T[st]
            parked = st == "PARKED"
            hold = dict(path=[] if parked else ["FAULT_HOLD"], end="PARKED" if parked else "FAULT_HOLD", exit=1,
                        mode="parked" if parked else "scripted", rest_max=0.5, sync_max=-1.0 if parked else HOLD_SYNC)
            add(b, "drive-fault", "drive fault + EMCY 0x2310, leg 3", st, fault_kind="drive-fault", fault_leg=3,
                **({"drive_faults": [f"drive-fault@{t}:3:0x2310"]} if can else {"inject": [f"drive-fault@{t}:3:0x2310"]}), **hold)
            add(b, "stale", "stale feedback, leg 5 (silent drive)" if can else "stale feedback, leg 5 (frozen)", st,
                fault_kind="feedback-stale", fault_leg=5,
                **({"drive_faults": [f"silent@{t}:5"]} if can else {"inject": [f"freeze@{t}:5"]}), **hold)
            if can:
                add(b, "heartbeat", "heartbeat loss, leg 2", st, fault_kind="heartbeat-lost", fault_leg=2,
                    drive_faults=[f"heartbeat-stop@{t}:2"], **hold)
                add(b, "bus-off", "bus-off, bus of legs 4-6", st, fault_kind="bus-fault", fault_leg=0,
                    drive_faults=[f"bus-off@{t}:4"], **hold)
        if not can:
            for st in ("PARKED", "ENGAGED"):
                add(b, "heartbeat", "heartbeat loss", st, mode="n/a", note="the sim backend has no heartbeat (CAN rows)")
                add(b, "bus-off", "bus-off", st, mode="n/a", note="the sim backend has no bus (CAN rows)")
        # The same with brakes that close 0.1 s after a drive lets go: the
        # faulted leg is free that long (the others hold the platform), and
        # a park reports PARKED only once the brakes hold.
        add(b, "drive-fault-brake", "drive fault, leg 3; brakes close 0.1 s late", "ENGAGED", fault_kind="drive-fault",
            fault_leg=3, brake=BRAKE,
            **({"drive_faults": [f"drive-fault@{T['ENGAGED']}:3:0x2310"]} if can else {"inject": [f"drive-fault@{T['ENGAGED']}:3:0x2310"]}),
            path=["FAULT_HOLD"], end="FAULT_HOLD", exit=1, rest_max=0.5, sync_max=HOLD_SYNC, moved_max=BRAKE_MOVED)
        add(b, "park-brake", "none: a park whose brakes close 0.1 s late", "PARKING", brake=BRAKE, path=["PARKED"],
            end="PARKED", exit=0, stops=False)
        for st in ("ENGAGING", "ENGAGED", "PARKING"):
            t = T[st]
            hold = dict(path=["FAULT_HOLD"], end="FAULT_HOLD", exit=1, rest_max=0.5, sync_max=HOLD_SYNC)
            add(b, "glitch", "position glitch +20 mm, leg 6", st, fault_kind="feedback-jump", fault_leg=6,
                **({"drive_faults": [f"glitch@{t}:6:0.02"]} if can else {"inject": [f"glitch@{t}:6:0.02"]}), **hold)
            if can:
                if st == "ENGAGED":
                    add(b, "nan", "non-finite value from a drive", st, mode="n/a",
                        note="CiA 402 feedback is integer (0x6064, 0x606C): a drive cannot send one")
            else:
                add(b, "nan", "non-finite position, leg 1", st, fault_kind="feedback-non-finite", fault_leg=1,
                    inject=[f"nan@{t}:1"], **hold)
            # Short bursts: below the feedback timeout (5 ms), ridden through.
            ride = dict(path=[], end="PARKED", exit=0, dq_max=RIDE_DQ[b], rest_max=-1.0, stops=False)
            add(b, "lost-2", "lost frames: 2 cycles, leg 4", st,
                **({"drive_faults": [f"drop@{t}:4:0.0015"]} if can else {"inject": [f"freeze@{t}:4:0.002"]}), **ride)
        # Longer bursts and delays: beyond the feedback timeout -> stale.
        add(b, "lost-10", "lost frames: 10 cycles, leg 4", "ENGAGED", fault_kind="feedback-stale", fault_leg=4,
            **({"drive_faults": [f"drop@{T['ENGAGED']}:4:0.010"]} if can else {"inject": [f"freeze@{T['ENGAGED']}:4:0.010"]}),
            path=["FAULT_HOLD"], end="FAULT_HOLD", exit=1, rest_max=0.5, sync_max=HOLD_SYNC)
        add(b, "delay-2", "frames delayed 2 cycles, leg 3", "ENGAGED",
            **({"drive_faults": [f"delay@{T['ENGAGED']}:3:2"]} if can else {"inject": [f"delay@{T['ENGAGED']}:3:2"]}),
            path=[], end="PARKED", exit=0, dq_max=RIDE_DQ[b], stops=False)
        add(b, "delay-10", "frames delayed 10 cycles, leg 3", "ENGAGED", fault_kind="feedback-stale", fault_leg=3,
            **({"drive_faults": [f"delay@{T['ENGAGED']}:3:10"]} if can else {"inject": [f"delay@{T['ENGAGED']}:3:10"]}),
            path=["FAULT_HOLD"], end="FAULT_HOLD", exit=1, rest_max=0.5, sync_max=HOLD_SYNC)
        # The loop's own behaviour (stewart/runtime/monitors.hpp): the loop
        # cannot be trusted to stop the platform, so the drives hold on their
        # own (FAULT_HOLD). A seized leg (its brake holds it, its drive still
        # says "operation enabled"): following-error on that leg once |dq| has
        # been above 11 mm for 0.1 s; the other legs have moved on by then, so
        # the sync error is the seized leg's own ~50 mm (not bounded here).
        st = "ENGAGED"
        add(b, "seize", "seized leg 3 (brake not released)", st, fault_kind="following-error", fault_leg=3,
            **({"drive_faults": [f"seize@{T[st]}:3"]} if can else {"inject": [f"seize@{T[st]}:3"]}),
            path=["FAULT_HOLD"], end="FAULT_HOLD", exit=1, rest_max=0.5)
        # A drive whose torque scaling is wrong (x8, leg 2): the loop
        # oscillates (~160 Hz without delay on the sim, the platform's 111 Hz
        # twist on CAN, where every leg takes part and the leg whose commanded
        # force swings most first is named: not asserted there).
        add(b, "gain", "torque scaling x8, leg 2 (loop unstable)", st, fault_kind="oscillation", fault_leg=0 if can else 2,
            **({"drive_faults": [f"gain@{T[st]}:2:8"]} if can else {"inject": [f"gain@{T[st]}:2:8"]}),
            path=["FAULT_HOLD"], end="FAULT_HOLD", exit=1, rest_max=0.5, sync_max=HOLD_SYNC)
        # Every leg's encoder drifts at 2 m/s (no jump: the readings keep
        # making a pose, higher and higher) until they read beyond the hard
        # limits; the following-error and jump watchdogs are set out of the
        # way so that the range check is what sees it. A stop driven by those
        # readings would not be a controlled one: FAULT_HOLD, the drives'
        # quick stop (hal/actuators.hpp). The measured legs go on drifting,
        # so rest and sync are not judged from them; the drives' record says
        # what they received.
        drift = [f"drift@{T['ENGAGED']}:{leg}:2.0" for leg in range(1, 7)]
        add(b, "drift", "encoder drift 2 m/s, every leg", "ENGAGED", fault_kind="leg-out-of-range",
            **({"drive_faults": drift} if can else {"inject": drift}),
            config="[watchdog]\nfollowing_error = 5.0\nfeedback_jump = 1.0\n", beyond_limits=True,
            path=["FAULT_HOLD"], end="FAULT_HOLD", exit=1, stops=False)
        # The safety chain ([safety], docs/safety.md): the lines of SAFETY
        # (1 estop chain on leg 1's 0x60FD bit 31, 2 gate, 3 UPS and 4 enable
        # key on a CiA 401 module, node 20 of bus 0, 5 leg 3's upper limit
        # switch on its drive's 0x60FD bit 1); each opened in the states where
        # it changes something. On CAN the drive simulator plays the module
        # and the drives' bits.
        lines = dict(config=SAFETY, sim_args=["--io-module", "0:20"] if can else [])

        def opened(n, at, how="open"):
            """The knob that opens (or silences) SAFETY's input n at `at` s."""
            if not can:
                return {"inject": [f"input-{how}@{at}:{n}"]}
            if how == "silent":
                return {"drive_faults": [f"io-silent@{at}:20"]}
            return {"drive_faults": [{1: f"input@{at}:1:31:1", 5: f"input@{at}:3:1:1"}.get(n, f"io-input@{at}:20:1.{n - 2}:0")]}

        for st in ("PARKED", "ENGAGING", "ENGAGED", "PARKING"):
            parked = st == "PARKED"
            add(b, "estop", "emergency-stop chain opens", st, fault_kind="emergency-stop", **opened(1, T[st]),
                path=[] if parked else ["FAULT_HOLD"], end="PARKED" if parked else "FAULT_HOLD", exit=1,
                mode="parked" if parked else "scripted", rest_max=0.5, **lines)
        add(b, "gate", "interlock (gate) open from the start", "PARKED", at=0.0, **opened(2, 0), path=[], end="PARKED",
            exit=1, stops=False, refused="interlock-open", **lines)
        for st in ("ENGAGING", "ENGAGED"):
            add(b, "gate", "interlock (gate) opens", st, **opened(2, T[st]), path=["PARKING", "PARKED"], end="PARKED",
                exit=0, sync_max=1.0, **lines)
        add(b, "key", "enable key turned off", "ENGAGED", **opened(4, T["ENGAGED"]), path=["PARKING", "PARKED"],
            end="PARKED", exit=0, sync_max=1.0, **lines)
        add(b, "gate-silent", "the module goes silent" if can else "the gate's source goes silent", "ENGAGED",
            **opened(2, T["ENGAGED"], "silent"), path=["PARKING", "PARKED"] if not can else ["PARKING"],
            fault_kind="power-lost" if can else "", end="PARKED", exit=1 if can else 0, sync_max=1.0, **lines)
        add(b, "limit", "leg 3's upper limit switch", "ENGAGED", fault_kind="limit-switch", fault_leg=3,
            **opened(5, T["ENGAGED"]), path=["FAULT_HOLD"], end="FAULT_HOLD", exit=1, rest_max=0.5,
            sync_max=HOLD_SYNC, **lines)
        for st in ("PARKED", "ENGAGED"):
            parked = st == "PARKED"
            add(b, "ups", "mains lost (UPS on battery)", st, fault_kind="power-lost", **opened(3, T[st]),
                path=[] if parked else ["PARKING", "PARKED"], end="PARKED", exit=1, mode="parked" if parked else "scripted",
                sync_max=-1.0 if parked else 1.0, **lines)
        # A drive's DC link low (EMCY 0x3220 on CAN, a warning: the drive
        # goes on holding its leg): the same park as mains lost, with or
        # without a [safety] power input.
        uv = [f"undervoltage@{T['ENGAGED']}:3"]
        add(b, "undervoltage", "leg 3's drive: DC link low", "ENGAGED", fault_kind="power-lost",
            **({"drive_faults": uv} if can else {"inject": uv}), path=["PARKING", "PARKED"], end="PARKED", exit=1,
            sync_max=1.0)
        if can:
            # The DC-link voltage itself (0x6079 in TPDO4, [can.drive]
            # dc_link_min), a drive that sends no EMCY for it: the same park.
            add(b, "dc-link-low", "leg 3's 0x6079 below dc_link_min", "ENGAGED", fault_kind="power-lost",
                drive_faults=[f"dc-link@{T['ENGAGED']}:3:300"], config="[can.drive]\ndc_link_min = 450\n",
                path=["PARKING", "PARKED"], end="PARKED", exit=1, sync_max=1.0)
        # The holding-brake test stewartd runs itself ([safety]
        # brake_test_at_park): none recorded at start, so it runs first,
        # parked (BRAKE_TEST: the drives enabled against their brakes), then
        # the scripted run engages; a brake that slips fails it, and the
        # engage is refused. The drives' requests are checked as everywhere.
        bt = ("[safety]\nbrake_test_record = \"{dir}/brake-test.toml\"\nbrake_test_every_parks = 1\n"
              "brake_test_at_park = true\n")
        add(b, "brake-test", "none: the brake test at the first park (none recorded)", "PARKED", at=0.0, config=bt,
            path=["BRAKE_TEST", "ENGAGING", "ENGAGED", "PARKING", "PARKED"], end="PARKED", exit=0, stops=False,
            parked_move=0.0025)  # the brakes' give (2.04 mm pulled, the plant's brake model) within the test's 5 mm
        slip = ["brake-slip@0:3:0.15"]
        add(b, "brake-test-slip", "leg 3's brake slips in the test at the first park", "PARKED", at=0.0, config=bt,
            **({"drive_faults": slip} if can else {"inject": slip}), path=["BRAKE_TEST", "PARKED"], end="PARKED",
            exit=1, stops=False, refused="brake-test-failed", parked_move=0.008)  # the slip (> 5 mm ends it) and the give
        # A stop during the test ends it (disabled, the brakes handed back)
        # and is taken as everywhere: operator-stop latched.
        add(b, "brake-test-stop", "operator stop during the brake test at the first park", "BRAKE_TEST", at=4.0, config=bt,
            inject=["stop@4"], fault_kind="operator-stop", path=["PARKED"], end="PARKED", exit=1, stops=False,
            parked_move=0.0025)
        # The machine: loop overruns. Controllable: a synchronised safe stop.
        safe = dict(fault_kind="loop-overrun", path=["SAFE_STOP", "PARKED"], end="PARKED", exit=1, rest_max=0.6, sync_max=1.0)
        for st in ("ENGAGING", "ENGAGED", "PARKING"):
            add(b, "overruns-10", "10 loop overruns in a row", st, inject=[f"overruns@{T[st]}:10"], **safe)
        add(b, "overruns-3", "3 loop overruns in a row (limit 5)", "ENGAGED", inject=[f"overruns@{T['ENGAGED']}:3"],
            path=[], end="PARKED", exit=0, dq_max=RIDE_DQ[b], stops=False)
        if can:
            # No SYNC for 50 ms: every drive's newest sample is 50 ms old when
            # the loop resumes, so the safe stop escalates to FAULT_HOLD.
            add(b, "stall", "the loop stalls 50 ms (no SYNC)", "ENGAGED", inject=[f"stall@{T['ENGAGED']}:0.05"],
                fault_kind="loop-overrun", path=["FAULT_HOLD"], end="FAULT_HOLD", exit=1, rest_max=0.5, sync_max=HOLD_SYNC)
        else:
            add(b, "stall", "the loop stalls 50 ms", "ENGAGED", inject=[f"stall@{T['ENGAGED']}:0.05"], **safe)
        add(b, "stop", "operator stop", "ENGAGED", inject=[f"stop@{T['ENGAGED']}"],
            fault_kind="operator-stop", path=["SAFE_STOP", "PARKED"], end="PARKED", exit=1, rest_max=0.6, sync_max=1.0)
        # SIGTERM: park first, then leave, exit 0.
        for st in ("ENGAGING", "ENGAGED"):
            add(b, "sigterm", "SIGTERM", st, inject=[f"sigterm@{T[st]}"], path=["PARKING", "PARKED"], end="PARKED", exit=0,
                sync_max=1.0)
        # The host's setpoints.
        add(b, "stream-timeout", "setpoint stream stops mid-motion", "ENGAGED", mode="stream-timeout",
            path=["PARKING", "PARKED"], end="PARKED", exit=0, sync_max=1.0)
        # (wall clock: on a loaded machine the late cycles add to |dq|, hence 5 mm here)
        add(b, "stream-outside", "setpoints outside the workspace (host)", "ENGAGED", mode="stream-outside",
            path=["PARKING", "PARKED"], end="PARKED", exit=0, dq_max=5.0, stops=False)
        add(b, "bad-trajectory", "trajectory outside the workspace (file)", "BOOT", mode="bad-trajectory", end="", exit=2)
    return out


# --------------------------------------------------------------------------- running one row

def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


# The safety lines of the safety rows (docs/safety.md; numbered as listed).
SAFETY = """[safety]
power_hold_time = 120
[safety.inputs.estop]
role = "estop_chain"
source = "drive"
leg = 1
bit = 31
[safety.inputs.gate]
role = "interlock"
source = "io"
bus = 0
node = 20
bit = 0
[safety.inputs.ups]
role = "power"
source = "io"
bus = 0
node = 20
bit = 1
[safety.inputs.key]
role = "enable_key"
source = "io"
bus = 0
node = 20
bit = 2
[safety.inputs.leg3-upper]
role = "limit"
source = "drive"
leg = 3
bit = 1
"""


# Every row's bus directory (CanArgs), removed when the matrix ends.
_BUS_ROOTS = []
atexit.register(lambda: [shutil.rmtree(d, ignore_errors=True) for d in _BUS_ROOTS])


class CanArgs:
    """The fields closed_loop.can_config reads."""

    def __init__(self, out, feedback_timeout=0.0, relaxed=False, heartbeat_timeout_ms=60):
        # The user-space buses' sockets live in a short directory of their
        # own: a Unix socket path holds at most 107 bytes, and a row's folder
        # below a long build path (plus a socket name with a 7-digit PID) did
        # not fit ("the socket path ... is 108 bytes": the row failed at start).
        root = tempfile.mkdtemp(prefix="fm-")
        _BUS_ROOTS.append(root)
        self.bus = [f"udp:{os.path.join(root, 'bus0')}", f"udp:{os.path.join(root, 'bus1')}"]
        self.rate = 1000.0
        self.feedback_timeout = feedback_timeout
        self.relaxed_timing = relaxed
        self.sdo_timeout = 0.05
        self.heartbeat_ms = 20
        # Half a second: on a loaded machine a drive simulator can be starved for
        # 100 ms, and a lockstep cycle that gives up sooner runs on stale feedback
        # (a delay the law was not tuned for), which is not the row under test.
        self.lockstep_timeout = 0.5
        self.heartbeat_timeout_ms = heartbeat_timeout_ms
        self.master_heartbeat_ms = 20
        self.boot_timeout = 2.0
        self.overrun_max_periods = 1000.0  # relaxed rows: one cycle up to 1 s late


def host_table(row_dir, port, with_key):
    text = f"""[host]
enable = true
bind_address = "127.0.0.1"
port = {port}
telemetry_to = "127.0.0.1:{port + 1}"
telemetry_rate_hz = 50
"""
    if with_key:
        # Authenticated (stewartctl hostile sends its bad values with valid tags).
        key = os.path.join(row_dir, "host.key")
        with open(key, "wb") as f:
            f.write(os.urandom(32))
        os.chmod(key, 0o600)
        text += f'key_file = "{key}"\n'
    return text


def free_port_pair():
    import socket
    for _ in range(100):
        s1 = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s1.bind(("127.0.0.1", 0))
        port = s1.getsockname()[1]
        s2 = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s2.bind(("127.0.0.1", port + 1))
        except OSError:
            s1.close()
            s2.close()
            continue
        s1.close()
        s2.close()
        return port
    raise RuntimeError("no free UDP port pair on 127.0.0.1")


def config_text(a, row, row_dir):
    # The setpoint rows run on the wall clock (the host streams in real
    # time). A shared CI machine is late there now and then; the timing
    # watchdogs (they have rows of their own) are relaxed for them. On CAN
    # the drive simulator runs with --real-time: a cycle stewartd skips is a
    # period the plant moves through, as real axes would.
    relaxed = row.mode in ("stream-timeout", "stream-outside")
    # Where the machine allows it (root, or an rtprio limit) they run with
    # SCHED_FIFO, stewartd's loop and the drive simulator: beside other
    # CPU-bound work an ordinary process is stopped for 100 ms at a time,
    # longer than any control loop rides through. Without it a row whose loop
    # was that late is not judged (measure() says so).
    if row.backend == "can":
        ca = CanArgs(row_dir, 0.2, True, 1000) if relaxed else CanArgs(row_dir)
        ca.brake = row.brake
        text = closed_loop.can_config(ca, os.path.abspath(a.platform))
    else:
        text = f"""# Generated by tests/reliability/fault_matrix.py
platform_file = "{os.path.abspath(a.platform)}"
[backend]
type = "sim"
[loop]
rate_hz = 1000
"""
        if relaxed:
            text += "[watchdog]\noverrun_consecutive = 1000\noverrun_max_periods = 1000.0\n"
        if row.brake > 0:
            text += f"[sim.drive]\nbrake_engage_delay = {row.brake}\n"
    text = add_keys(text, row.config.replace("{dir}", row_dir))  # {dir}: the row's folder
    # Setpoint rows: the host engages quickly (the scripted run uses the defaults).
    if row.mode in ("stream-timeout", "stream-outside"):
        text += "[motion]\nengage_velocity = 0.4\nengage_acceleration = 2.0\n"
        if can_have_fifo():
            text += f"[realtime]\nenable = true\nrequired = true\npriority = {FIFO_LOOP}\nprefault_heap_kib = 4096\n"
    return text


def add_keys(text, extra):
    """text with extra's tables added, keys going into a table text has already
    (TOML allows a table once)."""
    table = None
    for line in extra.splitlines():
        if line.startswith("["):
            table = line.strip()
            if table not in text.splitlines():
                text += ("" if text.endswith("\n") else "\n") + table + "\n"
            continue
        if not line.strip():
            continue
        lines = text.splitlines()
        at = lines.index(table)
        lines.insert(at + 1, line)
        text = "\n".join(lines) + "\n"
    return text


# SCHED_FIFO priorities of the real-time rows: stewartd's loop above the
# drive simulator (the plant), both above every ordinary process.
FIFO_LOOP = 80
FIFO_DRIVES = 70


def can_have_fifo():
    """True when this process may give its children SCHED_FIFO at FIFO_LOOP."""
    import resource
    try:
        soft, _ = resource.getrlimit(resource.RLIMIT_RTPRIO)
    except (AttributeError, OSError):
        soft = 0
    return os.geteuid() == 0 or soft == resource.RLIM_INFINITY or soft >= FIFO_LOOP


def fifo_drives():
    # preexec_fn of the drive simulator in the real-time rows.
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(FIFO_DRIVES))


def bad_trajectory(path):
    # Z climbs to 3.6 m at t = 1 s: outside the pose box and the soft leg limits.
    with open(path, "w", encoding="utf-8") as f:
        f.write("t,X,Y,Z,alpha,beta,gamma\n")
        for k in range(21):
            t = k * 0.1
            f.write(f"{t:.1f},0,0,{1.8 + 1.8 * min(t, 1.0):.4f},0,0,0\n")


def stream_trajectory(path):
    # 2.5 s: rest at neutral, then a 0.25 Hz sway in X and heave in Z that is
    # cut at t = 2.5 s, at its fastest (the host stops sending there).
    with open(path, "w", encoding="utf-8") as f:
        f.write("t,X,Y,Z,alpha,beta,gamma\n")
        n = 251
        for k in range(n):
            t = k * 0.01
            s = 0.0 if t < 0.5 else t - 0.5
            x = 0.15 * math.sin(2 * math.pi * 0.25 * s) * min(1.0, s / 0.5)
            z = 2.2 + 0.08 * math.sin(2 * math.pi * 0.25 * s) * min(1.0, s / 0.5)
            f.write(f"{t:.2f},{x:.6f},0,{z:.6f},0,0,0\n")


def run_row(a, row):
    d = os.path.join(a.out, row.key)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    res = {"row": row, "dir": d, "failures": [], "exit": None}
    if row.mode == "n/a":
        return res
    port = free_port_pair() if row.mode != "scripted" and row.mode != "bad-trajectory" else 0
    cfg = os.path.join(d, "stewartd.toml")
    text = config_text(a, row, d)
    if row.mode in ("parked", "stream-timeout", "stream-outside"):
        text += host_table(d, port, row.mode != "parked")
    write(cfg, text)
    log = os.path.join(d, "stewartd.csv")
    traj = "paper"
    if row.mode == "bad-trajectory":
        traj = os.path.join(d, "outside.csv")
        bad_trajectory(traj)
    speed = "1" if row.mode in ("stream-timeout", "stream-outside") else "max"
    args = [a.stewartd, "--config", cfg, "--speed", speed, "--log", log, "--no-status"]
    drives = os.path.join(d, "drives.csv")
    if row.backend == "sim" and row.mode != "bad-trajectory":
        args += ["--drive-record", drives]
    if row.mode in ("scripted", "bad-trajectory"):
        args += ["--trajectory", traj]  # the host rows: the host is the reference (stewartd refuses both)
    for spec in row.inject:
        args += ["--inject", spec]
    if row.mode == "parked":
        # Long enough in wall time too for the CAN master's heartbeat
        # consumer (its timeout must pass on the loop's and the wall clock).
        args += ["--duration", "5.0" if row.backend == "can" else "2.0"]

    sim = None
    sim_out = None
    if row.backend == "can":
        sim_args = [a.drive_sim, "--config", cfg, "--exit-after-idle", "3", "--record-inputs", drives] + row.sim_args
        if speed == "1":
            # stewartd in real time: a cycle it skips (woken too late on a
            # loaded machine) is a period the plant moves through too.
            sim_args.append("--real-time")
        for spec in row.drive_faults:
            sim_args += ["--fault", spec]
        sim_out = open(os.path.join(d, "drive-sim.txt"), "w", encoding="utf-8")
        fifo = fifo_drives if speed == "1" and can_have_fifo() else None
        sim = subprocess.Popen(sim_args, stdout=sim_out, stderr=subprocess.STDOUT, preexec_fn=fifo)
        deadline = time.monotonic() + 30
        while sim.poll() is None and time.monotonic() < deadline:
            if "ready:" in open(os.path.join(d, "drive-sim.txt"), encoding="utf-8", errors="replace").read():
                break
            time.sleep(0.02)
        if sim.poll() is not None:
            res["failures"].append(f"stewart-drive-sim exited at start with {sim.returncode}")
    write(os.path.join(d, "command.txt"), " ".join(args) + "\n")
    err = open(os.path.join(d, "stewartd.txt"), "w", encoding="utf-8")
    t0 = time.monotonic()
    steal0 = steal_seconds()
    p = subprocess.Popen(args, stdout=err, stderr=subprocess.STDOUT)
    ctl_out = []
    if row.mode in ("stream-timeout", "stream-outside"):
        ctl_out = drive_host(a, row, d, cfg, port, p, log)
    try:
        rc = p.wait(timeout=a.timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        rc = p.wait()
        res["failures"].append(f"stewartd did not finish within {a.timeout} s")
    err.close()
    res["wall"] = time.monotonic() - t0
    res["steal"] = steal_seconds() - steal0
    res["exit"] = rc
    res["ctl"] = ctl_out
    if ctl_out:
        write(os.path.join(d, "stewartctl.txt"), "\n".join(ctl_out) + "\n")
    if sim is not None:
        sim.send_signal(signal.SIGTERM)
        try:
            sim.wait(timeout=10)
        except subprocess.TimeoutExpired:
            sim.kill()
            res["failures"].append("stewart-drive-sim did not exit on SIGTERM")
        sim_out.close()
        res["drive_sim"] = open(os.path.join(d, "drive-sim.txt"), encoding="utf-8", errors="replace").read()
    res["stewartd"] = open(os.path.join(d, "stewartd.txt"), encoding="utf-8", errors="replace").read()
    return res


def wait_state(p, log, state, after_t=0.0, timeout=60.0):
    """Waits until the log (written as the run goes) shows `state` at t >= after_t; returns that t or None."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and p.poll() is None:
        try:
            with open(log, encoding="utf-8", errors="replace") as f:
                for line in f:
                    parts = line.split(",", 3)
                    if len(parts) > 3 and parts[2] == state and parts[0].isdigit() and float(parts[1]) >= after_t:
                        return float(parts[1])
        except OSError:
            pass
        time.sleep(0.1)
    return None


def drive_host(a, row, d, cfg, port, p, log):
    """The host side of the setpoint rows: engage, stream, then misbehave; SIGTERM once parked."""
    out = []
    ctl = [a.stewartctl, "--config", cfg, "--telemetry-port", str(port + 1)]
    # Wait for the socket.
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and p.poll() is None:
        if "listening on" in open(os.path.join(d, "stewartd.txt"), encoding="utf-8", errors="replace").read():
            break
        time.sleep(0.05)
    traj = os.path.join(d, "stream.csv")
    stream_trajectory(traj)
    stream = subprocess.Popen(ctl + ["stream", traj, "--rate", "60", "--engage", "--wait-timeout", "30"],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if row.mode == "stream-outside":
        # While the stream plays (once ENGAGED), authenticated setpoints outside the workspace.
        if wait_state(p, log, "ENGAGED") is not None:
            time.sleep(1.0)
            hostile = [a.stewartctl, "--config", cfg, "--telemetry-port", "0"]  # the stream has the telemetry port
            h = subprocess.run(hostile + ["hostile", "--only", "outside-box,outside-legs", "--count", "100", "--rate", "200"],
                               capture_output=True, text=True, check=False)
            out.append(h.stdout.strip() + h.stderr.strip())
    try:
        so, _ = stream.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        stream.kill()
        so, _ = stream.communicate()
    out.append(so.strip())
    # The stream is over: stewartd holds, then parks on its own. Leave once parked.
    t_eng = wait_state(p, log, "ENGAGED")
    if t_eng is not None:
        wait_state(p, log, "PARKED", after_t=t_eng, timeout=30)
    if p.poll() is None:
        p.send_signal(signal.SIGTERM)
    return out


# --------------------------------------------------------------------------- measuring

def steal_seconds():
    """CPU time the hypervisor took from this (virtual) machine since boot [s]
    (/proc/stat's steal column, all CPUs); 0 where there is none."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            fields = f.readline().split()
        return int(fields[8]) / os.sysconf("SC_CLK_TCK") if len(fields) > 8 else 0.0
    except (OSError, ValueError):
        return 0.0


def not_real_time(res):
    """A real-time row (the host streams) whose loop did not get the machine is
    not judged: its failures are set aside and the row says why. Without
    SCHED_FIFO: a loop stopped for longer than anything rides through. With
    it: the hypervisor took more than STEAL_LIMIT of the machine's CPU time
    while the row ran (SCHED_FIFO inside a virtual machine does not keep its
    vCPUs running); otherwise the row is judged, however late it ran."""
    row = res["row"]
    if not row.mode.startswith("stream") or not res["failures"]:
        return
    if can_have_fifo():
        cpu = res.get("wall", 0.0) * (os.cpu_count() or 1)
        stolen = res.get("steal", 0.0)
        if cpu > 0.0 and stolen > STEAL_LIMIT * cpu:
            res["not_judged"] = (f"the hypervisor took {stolen:.1f} s of the machine's {cpu:.1f} CPU-seconds while the row "
                                 f"ran ({100.0 * stolen / cpu:.0f} %, over {100.0 * STEAL_LIMIT:.0f} %): SCHED_FIFO cannot keep "
                                 f"a virtual machine's CPUs running; set aside: " + "; ".join(res["failures"]))
            res["failures"] = []
        return
    m = re.search(r"(\d+) overruns \(worst ([0-9.]+) us\)", res.get("stewartd", ""))
    if m and float(m.group(2)) > NOT_REAL_TIME_US:
        res["not_judged"] = (f"no SCHED_FIFO here and the loop was stopped for up to {float(m.group(2)) / 1e3:.0f} ms "
                             f"({m.group(1)} overruns; over {NOT_REAL_TIME_US / 1e3:.0f} ms no control loop rides through): "
                             f"set aside: " + "; ".join(res["failures"]))
        res["failures"] = []


# [us] a stop of the loop longer than this means it did not run in real time.
NOT_REAL_TIME_US = 20_000.0
# The share of the machine's CPU time the hypervisor may take while a
# real-time row runs before the row is not judged.
STEAL_LIMIT = 0.02


def read_log(path):
    with open(path, encoding="utf-8") as f:
        rows_ = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    if not rows_:
        return [], {}
    h = {name: i for i, name in enumerate(rows_[0])}
    return rows_[1:], h


# --------------------------------------------------------------------------- what the drives received
# Written from hal/actuators.hpp's contract and CiA 402 (docs/can-backend.md),
# not from the C++ checks of tests/hal_contract.

def cw_intent(cw):
    if cw & 0x0080:
        return "fault-reset"
    if (cw & 0x0007) in (0x0006, 0x0007):  # shutdown, switch on, enable operation: the master enabling
        return "enable"
    if (cw & 0x0006) == 0x0002:
        return "quick-stop"
    return "disable"


def read_drives(path, backend):
    """[(t, [(intent, fresh, enabled, force_or_None) x 6])] from a drive record, or raises ValueError."""
    cycles = []
    with open(path, encoding="ascii") as f:
        head = f.readline().strip()
        want = "t,leg,controlword,torque_permille,rpdo,statusword" if backend == "can" else "t,leg,request,state,force,written"
        if head != want:
            raise ValueError(f"{path}:1: not a drive record: {head!r}")
        row = []
        prev_fault = [False] * 6
        for n, line in enumerate(f, 2):
            if line.startswith("# dropped"):
                raise ValueError(f"{path}:{n}: {line.strip()}")
            p = line.strip().split(",")
            if len(p) != 6 or int(p[1]) != len(row) + 1:
                raise ValueError(f"{path}:{n}: malformed: {line.strip()!r}")
            leg = int(p[1]) - 1
            if backend == "can":
                cw, sw = int(p[2], 16), int(p[5], 16)
                enabled = (sw & 0x6F) == 0x27           # operation enabled
                fault = (sw & 0x4F) in (0x08, 0x0F)     # fault, fault reaction active
                row.append((cw_intent(cw), p[4] == "1", enabled, int(p[3])))
            else:
                req, state = p[2], p[3]
                fault = state == "fault"
                if req == "quick-stop" and state != "quick-stop":
                    req = "disable"   # as the CAN master: a drive not running gets "disable voltage"
                if req == "fault-reset" and not prev_fault[leg]:
                    req = "disable"   # the edge reaches only a drive in fault
                row.append((req, p[5] == "1", state == "enabled", float(p[4])))
            prev_fault[leg] = fault
            if len(row) == 6:
                cycles.append((float(p[0]), row))
                row = []
    return cycles


NEAR_ZERO_PERMILLE = 10  # [permille of rated torque] ~56 N on the reference drives


def zero_runs(forces):
    """Indices of the zero forces that are not a zero crossing: of each run of
    zeros, unless it is at most 2 long between forces of opposite sign (on CAN
    a force of a few newtons is sent as 0 permille)."""
    bad = []
    k = 0
    while k < len(forces):
        if forces[k] != 0:
            k += 1
            continue
        j = k
        while j < len(forces) and forces[j] == 0:
            j += 1
        before = forces[k - 1] if k > 0 else 0
        after = forces[j] if j < len(forces) else 0
        if not (j - k <= 2 and before * after < 0):
            bad.extend(range(k, j))
        k = j
    return bad


def intent_change_after(path, backend, at):
    """The first cycle's time (the drive record's) at or after `at` in which a
    drive's request differs from the cycle before, or None."""
    prev = None
    for t, row in read_drives(path, backend):
        intents = tuple(x[0] for x in row)
        if prev is not None and t >= at - 1e-9 and intents != prev:
            return t
        prev = intents
    return None


def check_drives(path, backend):
    """(summary, failures): each leg's requests in order and the cycles that broke the contract."""
    cycles = read_drives(path, backend)
    seq = [[] for _ in range(6)]
    bad = []
    torque = 0
    runs = [[] for _ in range(6)]  # per leg: the current run of torque cycles [(t, force)]

    def close(i):
        for k in zero_runs([f for _, f in runs[i]]):
            bad.append(f"t={runs[i][k][0]:.3f} s leg {i + 1}: enabled, in torque, zero force")
        runs[i] = []

    for t, row in cycles:
        # A cycle whose whole command passed near zero (the law computed a
        # few newtons on every leg, one or two sent as 0 permille: seen after
        # a late cycle): its zeros are computed values. A zero written for
        # want of a command is exact, and beside real forces or on every leg.
        live = [force for intent, _, enabled, force in row if enabled and intent == "enable"]
        computed = backend == "can" and any(f != 0 for f in live) and all(abs(f) <= NEAR_ZERO_PERMILLE for f in live)
        for i, (intent, fresh, enabled, force) in enumerate(row):
            if not seq[i] or seq[i][-1] != intent:
                seq[i].append(intent)
            if enabled and intent == "enable":
                torque += 1
                if not fresh:
                    bad.append(f"t={t:.3f} s leg {i + 1}: enabled, in torque, no command")
                runs[i].append((t, force if force != 0 or not computed else 1e-3))
            else:
                close(i)
    for i in range(6):
        close(i)
    bad.sort()
    short = {"disable": "dis", "enable": "en", "quick-stop": "qs", "fault-reset": "reset"}
    texts = [">".join(short[x] for x in s) for s in seq]
    if all(x == texts[0] for x in texts):
        summary = texts[0]
    else:
        summary = "; ".join(f"leg {i + 1} {x}" for i, x in enumerate(texts) if x != texts[0] or i == 0)
    summary += f", {len(bad)} gaps" if torque else ", never in torque"
    fails = [f"the drives broke the output contract in {len(bad)} leg-cycles, first: {bad[0]}"] if bad else []
    return summary, fails


def measure(a, res, limits):
    row = res["row"]
    f = res["failures"]
    m = {"state": "-", "reaction": "-", "rest": None, "end": None, "sync": None, "dq": None, "log": "-"}
    res["m"] = m
    if row.mode == "n/a":
        m["reaction"] = "n/a: " + row.note
        return
    rc = res["exit"]
    text = res.get("stewartd", "")
    if row.mode == "bad-trajectory":
        m["state"] = "BOOT"
        m["reaction"] = f"refused, exit {rc}"
        if rc != row.exit:
            f.append(f"exit {rc}, expected {row.exit}")
        if "nothing was enabled" not in text and "outside" not in text:
            f.append("stewartd did not say why it refused the trajectory")
        if os.path.exists(os.path.join(res["dir"], "stewartd.csv")):
            f.append("a log was opened: stewartd started before refusing the trajectory")
        if row.backend == "can":
            # Refused before the bus was opened: the drives received nothing at all.
            ds = res.get("drive_sim", "")
            mm = re.search(r"frames received (\d+)", ds)
            if not mm:
                f.append("no summary line from stewart-drive-sim")
            elif int(mm.group(1)) != 0:
                f.append(f"the drives received {mm.group(1)} frames: stewartd talked to them before refusing")
        m["log"] = "none (refused)"
        m["end"] = 0.0
        return
    drives = os.path.join(res["dir"], "drives.csv")
    try:
        m["drives"], fails = check_drives(drives, row.backend)
        f.extend(fails)
        first_intent_change = intent_change_after(drives, row.backend, row.at)
    except (OSError, ValueError) as e:
        m["drives"] = "-"
        first_intent_change = None
        f.append(f"no drive record: {e}")
    log = os.path.join(res["dir"], "stewartd.csv")
    why = closed_loop.log_complete(log)
    m["log"] = "complete" if not why else "INCOMPLETE"
    if why:
        f.append(f"log not complete: {why}")
    try:
        recs, h = read_log(log)
    except OSError as e:
        f.append(f"no log: {e}")
        return
    if not recs:
        f.append("empty log")
        return
    it, ist, ifl, ilg = h["t"], h["state"], h["fault"], h["fault_leg"]
    iq = [h[f"q{k}"] for k in range(1, 7)]
    ieps = [h[f"eps{k}"] for k in range(1, 7)]
    idq = [h[f"dq{k}"] for k in range(1, 7)]
    t = [float(r[it]) for r in recs]
    # The reaction's first command: the first cycle from the cause on whose
    # commands differ -- a drive's request (the controlword on CAN: disable,
    # quick stop) or the loop's state (a park's path, in that cycle's
    # forces). On CAN the commands of the cycle at loop time t go out with
    # the SYNC the drive simulator counts as t + 1 period (lockstep).
    period = 1.0 / limits.get("rate_hz", 1000.0)
    state_change = next((t[k] for k in range(1, len(recs)) if t[k] >= row.at - 1e-9 and recs[k][ist] != recs[k - 1][ist]), None)
    if state_change is not None and row.backend == "can":
        state_change += period
    firsts = [x for x in (first_intent_change, state_change) if x is not None]
    if firsts and row.at > 0.0 and row.mode not in ("parked",) and row.path:
        m["stop"] = 1e3 * (min(firsts) - row.at)
    # Where the fault (or the injection) lands.
    k0 = next((k for k, r in enumerate(recs) if r[ifl] != "none"), None)
    latched = k0 is not None
    if not latched:
        k0 = next((k for k, tk in enumerate(t) if tk >= row.at), len(recs) - 1)
        if row.mode == "stream-timeout":
            # The first record after the stream's last accepted setpoint: where the reference stops moving.
            k0 = stream_end_index(recs, h)
        elif row.mode == "stream-outside":
            # The hostile burst starts 1 s into ENGAGED.
            te = next((tk for tk, r in zip(t, recs) if r[ist] == "ENGAGED"), 0.0)
            k0 = next((k for k, tk in enumerate(t) if tk >= te + 1.0), len(recs) - 1)
    state_at = recs[k0 - 1][ist] if latched and k0 > 0 else recs[k0][ist]
    m["state"] = state_at
    kind = recs[k0][ifl] if latched else ""
    leg = int(recs[k0][ilg]) + 1 if latched and int(recs[k0][ilg]) >= 0 else 0
    path = []
    for r in recs[k0:]:
        if not path or path[-1] != r[ist]:
            path.append(r[ist])
    if path and path[0] == state_at:
        path = path[1:]
    reaction = (f"{kind}" + (f" leg {leg}" if leg else "")) if latched else "no fault"
    reaction += " -> " + (" -> ".join(path) if path else f"stays {state_at}") + f", exit {rc}"
    m["reaction"] = reaction
    # Measurements from the record after k0 on (k0 holds the bad sample of a
    # glitch), over the finite values (a NaN leg stays NaN).
    t0 = t[k0]
    m["end"] = t[-1] - t0
    after = recs[k0 + 1:] or recs[k0:]
    if state_at in ("PARKED", "BRAKE_TEST"):
        # Nothing tracks while parked: what matters is that nothing moved.
        q0 = [float(recs[k0][i]) for i in iq]
        parked = list(itertools.takewhile(lambda r: r[ist] in ("PARKED", "BRAKE_TEST"), after))
        moved = max((abs(float(r[i]) - q0[j]) for r in parked for j, i in enumerate(iq) if math.isfinite(float(r[i]))),
                    default=0.0)
        m["rest"] = 0.0
        if row.parked_move != PARKED_MOVE:
            m["moved"] = moved * 1e3
        if moved > row.parked_move:
            f.append(f"a leg moved {moved * 1e3:.3f} mm while parked (allowed {row.parked_move * 1e3} mm)")
    else:
        # How far a leg went from where the fault found it (back again or not).
        q0 = [float(recs[k0][i]) for i in iq]
        m["moved"] = 1e3 * finite_max(abs(float(r[i]) - q0[j]) for r in after for j, i in enumerate(iq))
        m["sync"] = 1e3 * finite_max(abs(float(r[i])) for r in after for i in ieps)
        m["dq"] = 1e3 * finite_max(abs(float(r[i])) for r in after for i in idq)
        m["rest"] = rest_time(recs, t, iq, k0) if row.stops else None
    # Expectations.
    if state_at != row.state:
        f.append(f"the fault landed in {state_at}, not {row.state} (injection at t={row.at} s; adjust the row's time)")
    if row.fault_kind:
        if kind != row.fault_kind:
            f.append(f"fault {kind or 'none'}, expected {row.fault_kind}")
        if row.fault_leg and leg != row.fault_leg:
            f.append(f"fault on leg {leg}, expected leg {row.fault_leg}")
        m_text = f"FAULT {row.fault_kind}"
        if m_text not in text:
            f.append(f"stewartd did not print '{m_text}'")
    elif latched:
        f.append(f"a fault latched ({kind}), expected none")
    if not subsequence(row.path, path):
        f.append(f"states {path}, expected {row.path} in order")
    if row.refused:
        last = recs[-1][h["refusal"]] if "refusal" in h else ""
        if last != f"engage:{row.refused}":
            f.append(f"the last record's refusal is {last!r}, expected 'engage:{row.refused}'")
        if "did not engage" not in text:
            f.append("stewartd did not say the scripted run did not engage")
        m["reaction"] = f"engage refused ({row.refused}), " + m["reaction"]
    if row.end and recs[-1][ist] != row.end:
        f.append(f"ended in {recs[-1][ist]}, expected {row.end}")
    if rc != row.exit:
        f.append(f"exit {rc}, expected {row.exit}")
    q_all = [float(r[i]) for r in recs for i in iq if math.isfinite(float(r[i]))]
    if not row.beyond_limits and (min(q_all) < limits["soft_min"] - 1e-4 or max(q_all) > limits["soft_max"] + 1e-4):
        f.append(f"a leg left the soft limits: {min(q_all):.4f}..{max(q_all):.4f} m")
    if row.rest_max >= 0 and (m["rest"] is None or m["rest"] > row.rest_max):
        f.append(f"at rest after {fmt(m['rest'])} s, allowed {row.rest_max} s")
    if row.sync_max >= 0 and (m["sync"] is None or m["sync"] > row.sync_max):
        f.append(f"worst sync error {m['sync']:.3f} mm, allowed {row.sync_max} mm")
    if row.dq_max >= 0 and (m["dq"] is None or m["dq"] > row.dq_max):
        f.append(f"worst |dq| {m['dq']:.3f} mm, allowed {row.dq_max} mm")
    if row.moved_max >= 0 and (m.get("moved") is None or m["moved"] > row.moved_max):
        f.append(f"a leg moved {fmt(m.get('moved'))} mm from where the fault found it, allowed {row.moved_max} mm")
    if row.brake > 0 and not row.fault_kind:
        # A park with late brakes: the drives are disabled when the written
        # forces drop to zero for good; PARKED no sooner than row.brake after,
        # and no leg moves meanwhile (the drives hold their legs).
        itau = [h[f"tau{k}"] for k in range(1, 7)]
        kp = next((k for k in range(k0, len(recs)) if recs[k][ist] == "PARKED"), None)
        if kp is None:
            f.append("never PARKED")
        else:
            kz = kp
            while kz > k0 and all(float(recs[kz - 1][i]) == 0.0 for i in itau):
                kz -= 1
            braking = t[kp] - t[kz]
            qz = [float(recs[kz][i]) for i in iq]
            sag = 1e3 * max(abs(float(r[i]) - qz[j]) for r in recs[kz:] for j, i in enumerate(iq))
            m["moved"] = sag
            m["reaction"] = f"disabled, PARKED {braking:.3f} s later (brakes close {row.brake} s late), " + m["reaction"]
            if braking < row.brake - 0.0015:
                f.append(f"PARKED {braking:.4f} s after the disable, before the brakes hold ({row.brake} s)")
            if sag > PARKED_MOVE * 1e3:
                f.append(f"a leg moved {sag:.3f} mm while the brakes closed (allowed {PARKED_MOVE * 1e3} mm)")
    if row.mode == "stream-outside":
        hm = re.search(r"outside-pose-box (\d+)", text)
        lm = re.search(r"outside-leg-limits (\d+)", text)
        rejected = (int(hm.group(1)) if hm else 0) + (int(lm.group(1)) if lm else 0)
        m["reaction"] = f"{rejected} setpoints rejected, " + m["reaction"]
        if rejected < 100:
            f.append(f"only {rejected} of 100 setpoints outside the workspace rejected (stewartd's host summary)")
    if row.mode == "stream-timeout":
        # Hold, then park after [watchdog] reference_park_after (2 s).
        kp = next((k for k in range(k0, len(recs)) if recs[k][ist] == "PARKING"), None)
        if kp is None:
            f.append("never parked after the stream stopped")
        else:
            waited = t[kp] - t0
            m["reaction"] = f"hold {waited:.2f} s, then " + m["reaction"]
            # reference_park_after (2 s) counts from the last setpoint; the
            # reference stops ~0.1-0.2 s after it (interpolation delay,
            # extrapolation, the limiter's deceleration).
            if not 1.7 <= waited <= 2.3:
                f.append(f"parked {waited:.2f} s after the reference stopped, expected ~2 s ([watchdog] reference_park_after)")


def stream_end_index(recs, h):
    """Index of the first record after which the (host) reference no longer moves while ENGAGED."""
    ist = h["state"]
    ix = [h[n] for n in ("Xd", "Yd", "Zd", "alphad", "betad", "gammad")]
    last_move = None
    prev = None
    for k, r in enumerate(recs):
        if r[ist] != "ENGAGED":
            prev = None
            continue
        cur = [float(r[i]) for i in ix]
        if prev is not None and max(abs(x - y) for x, y in zip(cur, prev)) > 1e-9:
            last_move = k
        prev = cur
    return (last_move + 1) if last_move is not None else 0


def rest_time(recs, t, iq, k0):
    """Seconds from record k0 to the first REST_WINDOW in which no leg moves faster than REST_SPEED."""
    q = [[float(r[i]) for i in iq] for r in recs]
    start = None
    for k in range(max(k0, 1), len(recs)):
        dt = t[k] - t[k - 1]
        fast = dt <= 0 or max(abs(q[k][i] - q[k - 1][i]) for i in range(6)) / dt > REST_SPEED
        if fast:
            start = None
            continue
        if start is None:
            start = k
        if t[k] - t[start] >= REST_WINDOW:
            return t[start] - t[k0]
    return None


def finite_max(values):
    best = None
    for v in values:
        if math.isfinite(v) and (best is None or v > best):
            best = v
    return best


def subsequence(want, have):
    it = iter(have)
    return all(any(x == y for y in it) for x in want)


def fmt(x, digits=3):
    return "-" if x is None else f"{x:.{digits}f}"


# --------------------------------------------------------------------------- main

def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--stewartd", required=True)
    ap.add_argument("--drive-sim", required=True)
    ap.add_argument("--stewartctl", required=True)
    ap.add_argument("--platform", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--backend", default="both", choices=["sim", "can", "both"])
    ap.add_argument("--only", default="", help="run the rows whose key contains this")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--keep-logs", action="store_true", help="keep the CSV log of every row (default: only of failed rows)")
    a = ap.parse_args(argv)
    with open(a.platform, "rb") as fp:
        plat = tomllib.load(fp)
    legs = plat["platform"]["legs"] if "legs" in plat.get("platform", {}) else plat["legs"]
    limits = {"soft_min": float(legs["soft_min"]), "soft_max": float(legs["soft_max"])}
    todo = [r for r in rows() if (a.backend == "both" or r.backend == a.backend) and a.only in r.key]
    if a.list:
        for r in todo:
            print(r.key)
        return 0
    os.makedirs(a.out, exist_ok=True)
    start = time.monotonic()
    steal_start = steal_seconds()
    # The wall-clock rows first (they take longest), then the rest.
    todo.sort(key=lambda r: 0 if r.mode.startswith("stream") else 1)
    def run_and_measure(r):
        res = run_row(a, r)
        measure(a, res, limits)
        not_real_time(res)
        # A row's log is ~30 MB (every cycle): kept only for a row that failed.
        for name in ("stewartd.csv", "drives.csv"):
            path = os.path.join(res["dir"], name)
            if not res["failures"] and not a.keep_logs and os.path.exists(path):
                os.remove(path)
        return res

    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
        results = list(ex.map(run_and_measure, todo))
    order = {r.key: i for i, r in enumerate(rows())}
    results.sort(key=lambda res: order[res["row"].key])

    head = ("backend", "fault", "state", "reaction", "stop ms", "to rest s", "to end s", "sync mm", "|dq| mm", "moved mm", "log",
            "drives", "row")
    table = []
    for res in results:
        r, m = res["row"], res["m"]
        table.append((r.backend, r.fault, m["state"], m["reaction"], fmt(m.get("stop"), 0), fmt(m["rest"]), fmt(m["end"], 2), fmt(m["sync"]),
                      fmt(m["dq"]), fmt(m.get("moved")), m["log"], m.get("drives", "-"),
                      "n/a" if r.mode == "n/a" else ("not judged" if res.get("not_judged") else ("ok" if not res["failures"] else "FAIL"))))
    widths = [max(len(str(x[i])) for x in table + [head]) for i in range(len(head))]
    lines = ["  ".join(str(x[i]).ljust(widths[i]) for i in range(len(head))) for x in [head] + table]
    lines.insert(1, "  ".join("-" * w for w in widths))
    failed = [res for res in results if res["failures"]]
    n_rows = sum(1 for res in results if res["row"].mode != "n/a")
    lines.append("")
    n_not_judged = sum(1 for res in results if res.get("not_judged"))
    lines.append(f"fault matrix: {n_rows} rows run, {len(results) - n_rows} n/a, {len(failed)} failed, "
                 f"{n_not_judged} not judged (no real time), "
                 f"{time.monotonic() - start:.0f} s wall ({a.jobs} at a time), {steal_seconds() - steal_start:.1f} CPU-s "
                 f"taken by the hypervisor; rest = no leg faster than "
                 f"{REST_SPEED * 1e3:.0f} mm/s for {REST_WINDOW * 1e3:.0f} ms; sync = max |dq_i - dq_i+1| from the fault on")
    for res in failed:
        for why in res["failures"]:
            lines.append(f"FAIL {res['row'].key}: {why}  (see {res['dir']})")
        if res["row"].mode.startswith("stream"):
            lines.append(f"     {res['row'].key}: {res.get('steal', 0.0):.2f} CPU-s taken by the hypervisor in its "
                         f"{res.get('wall', 0.0):.0f} s")
    for res in results:
        if res.get("not_judged"):
            lines.append(f"NOT JUDGED {res['row'].key}: {res['not_judged']}  (see {res['dir']})")
    text = "\n".join(lines) + "\n"
    write(os.path.join(a.out, "matrix.txt"), text)
    print(text, end="")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
