#!/usr/bin/env python3
"""tools/can-trace-check against synthetic traces: a correct boot and cycle
sequence passes; each kind of violation fails with its check named."""
import os
import subprocess
import sys
import tempfile

CHECK = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "can-trace-check")
NODES = [1, 2, 3]


def sdo(node, cmd, idx, sub=0, val=0, reply=False):
    data = bytes([cmd]) + idx.to_bytes(2, "little") + bytes([sub]) + val.to_bytes(4, "little")
    return ((0x580 if reply else 0x600) + node, data)


def good(cycles=50, period=0.001, drop_rpdo=None, extra=None, no_start=False, abort=False, drop_notes=(), zero_torque=None,
         enabled_from=0, crossing=None):
    t = 100.0
    out = []

    def emit(ident, data):
        nonlocal t
        out.append(f"({t:.6f}) vcan0 {ident:03X}#{data.hex().upper()}")
        t += 1e-5

    for n in NODES:
        emit(0x000, bytes([0x82, n]))
        emit(0x700 + n, b"\x00")
        for idx in (0x1000, 0x6502):
            emit(*sdo(n, 0x40, idx))
            emit(*sdo(n, 0x43, idx, val=0x00020192, reply=True))
        emit(*sdo(n, 0x2F, 0x6060, val=10))
        emit(*((0x580 + n, bytes([0x80, 0x60, 0x60, 0, 0, 0, 2, 6])) if abort else sdo(n, 0x60, 0x6060, reply=True)))
    if not no_start:
        emit(0x000, bytes([0x01, 0]))
    start = t
    for k in range(cycles):
        t = start + k * period
        for n in NODES:
            if drop_rpdo != (k, n):
                # Switched on until enabled_from, then enable operation with a torque.
                cw = 0x0F if k >= enabled_from - 1 else 0x07
                torque = 0 if zero_torque == (k, n) or cw != 0x0F else 0x10
                if crossing is not None and n == crossing[1] and k > crossing[0]:
                    torque = -0x10  # the force changed sign: through 0 at crossing[0]
                if crossing is not None and (k, n) == crossing:
                    torque = 0
                emit(0x200 + n, bytes([cw, 0]) + torque.to_bytes(2, "little", signed=True))
        emit(0x080, b"")
        for n in NODES:
            emit(0x180 + n, bytes([0x37 if k >= enabled_from else 0x33, 2, 0, 0, 0, 0]))
            emit(0x280 + n, bytes([0, 0, 0, 0, 0, 0]))
        if k % 20 == 0:
            for n in NODES:
                emit(0x700 + n, b"\x05")
            emit(0x77F, b"\x05")
        if extra and k == 10:
            emit(*extra)
        if k in drop_notes:  # what candump -d prints where it noticed lost frames
            out.append("DROPCOUNT: dropped 3 CAN frames on 'vcan0' socket (total drops 3)")
    return "\n".join(out) + "\n"


def run(trace, *args):
    with tempfile.NamedTemporaryFile("w", suffix=".log", delete=False) as f:
        f.write(trace)
        path = f.name
    try:
        p = subprocess.run([sys.executable, CHECK, path, "--nodes", "1,2,3", "--bus", "vcan0", *args],
                           capture_output=True, text=True, check=False)
        return p.returncode, p.stdout + p.stderr
    finally:
        os.unlink(path)


failures = 0


def expect(name, rc_want, trace, *args, contains=None):
    global failures
    rc, out = run(trace, *args)
    ok = rc == rc_want and (contains is None or contains in out)
    print(f"{'ok  ' if ok else 'FAIL'} {name}: rc={rc}" + ("" if ok else "\n" + out))
    failures += 0 if ok else 1


expect("correct trace passes", 0, good())
expect("wrong period fails", 1, good(period=0.002), contains="sync  FAIL")
expect("period 2 ms accepted with --period-ms 2", 0, good(period=0.002), "--period-ms", "2")
expect("--no-period skips the period", 0, good(period=0.002), "--no-period")
expect("a missing RPDO fails", 1, good(drop_rpdo=(5, 2)), contains="rpdo  FAIL")
expect("a missing RPDO where the recorder lost frames is not checked", 0, good(drop_rpdo=(5, 2), drop_notes={4}),
       contains="1 of 49 SYNC intervals not checked")
expect("the recorder's loss on another bus does not excuse it", 1,
       good(drop_rpdo=(5, 2), drop_notes={4}).replace("on 'vcan0'", "on 'vcan1'"), contains="rpdo  FAIL")
expect("lost frames in more than 10 % of the intervals fail", 1, good(drop_notes=set(range(0, 40, 3))),
       contains="lost  FAIL")
expect("a foreign id fails", 1, good(extra=(0x123, b"\xde\xad")), contains="ids   FAIL")
expect("a foreign id allowed", 0, good(extra=(0x123, b"\xde\xad")), "--allow-ids", "0x123")
expect("no NMT start fails", 1, good(no_start=True), contains="boot  FAIL")
expect("an SDO abort fails", 1, good(abort=True), contains="SDO abort 0x06020000")
expect("an unreadable trace is a usage error", 2, "garbage line\n")
expect("drives enabling after switched on pass", 0, good(enabled_from=10), contains="torque ok")
expect("torque 0 to an enabled drive fails", 1, good(zero_torque=(20, 3)), contains="torque FAIL")
expect("torque 0 with the controlword that enables a drive fails", 1, good(enabled_from=10, zero_torque=(9, 1)),
       contains="(enabling)")
expect("a torque crossing zero may read 0 once", 0, good(crossing=(25, 2)), contains="torque ok")
sys.exit(1 if failures else 0)
