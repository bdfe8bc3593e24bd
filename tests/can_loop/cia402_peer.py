#!/usr/bin/env python3
"""Six CiA 402 servo drives (nodes 1..6) on the user-space CAN bus, written
from the specifications (CiA 301 / CiA 402 as summarised in
../shared/docs/canopen-cia402.md, the master's contract in docs/can-backend.md)
and from the transport's wire format (drivers/can/include/stewart/can/bus_record.hpp),
not from the project's C++ drive code: a test peer that cannot agree with the
master by construction. Standard library only.

The legs never move: every drive reports one constant position (--position-counts,
default the reference platform's park length 3.030917 m (all six legs alike at
park Z = 1.8 m), zero_offset = hard_min 2.40 m, 13107200 counts/m: 8 269 557 counts), velocity 0, and as torque actual
the target torque it applies. A master that closes a position loop over these
drives must therefore latch a following error once it commands motion.

What a drive does (one Python object per node):
  NMT        0x81 reset node / 0x82 reset communication -> boot-up 0x700+n [00],
             pre-operational; 0x01 start, 0x02 stop, 0x80 pre-operational.
             SDO only in pre-operational/operational, PDOs only in operational.
  SDO        expedited upload/download server on 0x600+n -> 0x580+n, with the
             CiA 301 rules for PDO (re)mapping (abort 0x08000022 for a mapping
             written while the PDO is valid or an entry written while the count
             is not 0, 0x06040041 for an object that cannot be mapped, ...);
             unknown object 0x06020000; 0x1008 (device name) by segmented upload;
             segmented download and block requests 0x05040001.
  PDOs       power-on mapping in the style of the CiA 402 pre-defined set with
             ALL FOUR RPDOs and TPDOs VALID (--power-on-pdos valid, the default),
             so a master that does not disable what it does not use is seen.
             Synchronous RPDOs (type 0..240) are applied at the next SYNC,
             synchronous TPDOs are sent at every n-th SYNC, packed as mapped.
  Heartbeat  producer at 0x1017: counted in SYNC periods (0x1006, or
             --sync-period-us) while SYNCs come (the lockstep run: loop time =
             SYNC count), on the wall clock before the first SYNC and after
             1.1 s without one. Power-on 0x1017 = --power-on-heartbeat-ms (0 =
             off, the CiA 301 default), so the master's write is what starts it.
  CiA 402    the power state machine (controlword commands decoded by the CiA 402
             bit patterns), statusword with bit 4 voltage enabled, bit 9 remote,
             bit 12 in CST while operation enabled. Quick stop active (0x605A = 2)
             goes to switch on disabled at the next SYNC (the legs are at rest).

Protocol violations it can detect are collected (and printed) and make the exit
status 1: an SDO request that is not 8 bytes or is aborted by this server, a
mapping sequence against CiA 301, an RPDO shorter than its mapping, 5 SYNCs
without RPDO while operation enabled (CiA 402 drives' RPDO watchdog), the
master's heartbeat later than the 0x1016 consumer time counted in SYNCs, a
controlword jump that CiA 402 does not allow (e.g. 0x0F in switch on disabled).

Exit: on SIGTERM/SIGINT (the normal end: the test driver sends it after the
master exited), after --exit-after-idle S without any frame once the master
was seen, or at --timeout S of wall time (exit 3). The JSON summary (--out) is
written in every case. Exit 0 = no violation, 1 = violations, 2 = usage.

Runtime: it runs as long as the master; at 1 kHz lockstep a SYNC costs it
~0.1-0.3 ms of CPU for three drives on a bus, so the master's pace is the limit.
"""
import argparse
import errno
import json
import os
import select
import signal
import socket
import sys
import time
from collections import deque

MAGIC = 0x5C
VERSION = 1
KIND_FRAME = 0
KIND_HELLO = 1
HELLO = bytes([MAGIC, (VERSION << 4) | KIND_HELLO]) + bytes(14)

# NMT states as the heartbeat carries them
BOOTUP, STOPPED, OPERATIONAL, PREOP = 0x00, 0x04, 0x05, 0x7F
NMT_NAMES = {0x01: "start", 0x02: "stop", 0x80: "enter-pre-operational",
             0x81: "reset-node", 0x82: "reset-communication"}

# CiA 402 states and their statuswords (bit 4 voltage enabled where the power
# stage is on, bit 9 remote always; bit 12 added in CST while enabled)
NOT_READY, SOD, RTSO, SO, OE, QSA, FRA, FAULT = (
    "not-ready-to-switch-on", "switch-on-disabled", "ready-to-switch-on", "switched-on",
    "operation-enabled", "quick-stop-active", "fault-reaction-active", "fault")
STATUSWORD = {NOT_READY: 0x0200, SOD: 0x0240, RTSO: 0x0231, SO: 0x0233, OE: 0x0237,
              QSA: 0x0217, FRA: 0x021F, FAULT: 0x0208}

RATED_TORQUE_MNM = 10000
DEVICE_TYPE = 0x00020192          # CiA 402 (0x0192), servo drive (0x0002)
SUPPORTED_MODES = (1 << 7) | (1 << 8) | (1 << 9)   # CSP 8, CSV 9, CST 10
DEVICE_NAME = b"CiA 402 test peer (Python)"      # 0x1008, 26 bytes: four upload segments
MODE_CST = 10

# Objects a PDO can carry: index -> (bit length, signed, rpdo-mappable, tpdo-mappable)
MAPPABLE = {
    0x6040: (16, False, True, False), 0x6060: (8, True, True, False),
    0x6071: (16, True, True, False), 0x6072: (16, False, True, False),
    0x6041: (16, False, False, True), 0x6061: (8, True, False, True),
    0x6064: (32, True, False, True), 0x606C: (32, True, False, True),
    0x6077: (16, True, False, True), 0x603F: (16, False, False, True),
    0x1001: (8, False, False, True),
}


def le(value, size):
    return int(value & ((1 << (8 * size)) - 1)).to_bytes(size, "little")


def signed(value, bits):
    value &= (1 << bits) - 1
    return value - (1 << bits) if value & (1 << (bits - 1)) else value


# --------------------------------------------------------------------------
# Transport: the user-space bus (udp:DIR)

class Bus:
    def __init__(self, index, directory, log):
        self.index = index
        self.dir = directory = os.path.abspath(directory)
        self.log = log
        os.makedirs(directory, exist_ok=True)
        base = os.path.join(directory, f"cia402peer-{os.getpid()}-{index}")
        self.sock_path, self.hello_path = base + ".sock", base + ".hello"
        for p in (self.sock_path, self.hello_path):
            if os.path.exists(p):
                os.unlink(p)
        self.fs = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.fs.bind(self.sock_path)
        self.fs.setblocking(False)
        self.hs = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.hs.bind(self.hello_path)
        self.hs.setblocking(False)
        self.peers = {}                  # frame-socket path -> deque of pending records
        self.sent = self.received = self.malformed = self.busy = self.dropped = 0
        for name in sorted(os.listdir(directory)):
            path = os.path.join(directory, name)
            if not name.endswith(".sock") or path == self.sock_path:
                continue
            try:
                self.fs.sendto(HELLO, path[:-5] + ".hello")
                self.peers[path] = deque()
            except OSError:
                pass                     # a stale file of a gone transport

    def poll_hello(self):
        while True:
            try:
                data, addr = self.hs.recvfrom(64)
            except BlockingIOError:
                return
            if data == HELLO and addr and addr not in self.peers and addr != self.sock_path:
                self.peers[addr] = deque()
                self.log(f"bus {self.index}: peer {os.path.basename(addr)} joined")

    def recv(self):
        """One received frame (id, bytes) or None when the queue is empty."""
        while True:
            try:
                data, addr = self.fs.recvfrom(64)
            except BlockingIOError:
                return None
            if addr and addr not in self.peers and addr != self.sock_path:
                self.peers[addr] = deque()   # a sender we never got a hello from
            if (len(data) != 16 or data[0] != MAGIC or data[1] >> 4 != VERSION
                    or data[1] & 0x0F != KIND_FRAME or data[2] > 8
                    or any(data[8 + data[2]:])):
                self.malformed += 1
                continue
            flags = data[3]
            can_id = int.from_bytes(data[4:8], "little")
            self.received += 1
            if flags != 0:               # RTR / extended / error frames: not ours
                continue
            return can_id, bytes(data[8:8 + data[2]])

    def send(self, can_id, payload=b""):
        rec = bytes([MAGIC, (VERSION << 4) | KIND_FRAME, len(payload), 0]) + le(can_id, 4) \
            + payload + bytes(8 - len(payload))
        self.poll_hello()
        for q in self.peers.values():
            if len(q) >= 256:
                q.popleft()
                self.dropped += 1
            q.append(rec)
        self.flush()
        self.sent += 1

    def flush(self):
        gone = []
        for addr, q in self.peers.items():
            while q:
                try:
                    self.fs.sendto(q[0], addr)
                    q.popleft()
                except BlockingIOError:
                    self.busy += 1
                    break
                except OSError as e:
                    if e.errno in (errno.ECONNREFUSED, errno.ENOENT):
                        gone.append(addr)
                        break
                    if e.errno in (errno.ENOBUFS, errno.EAGAIN):
                        self.busy += 1
                        break
                    raise
        for addr in gone:
            del self.peers[addr]

    def pending(self):
        return any(self.peers.values())

    def close(self):
        for s in (self.fs, self.hs):
            s.close()
        for p in (self.sock_path, self.hello_path):
            try:
                os.unlink(p)
            except OSError:
                pass


# --------------------------------------------------------------------------
# One drive

class Abort(Exception):
    def __init__(self, code, why):
        super().__init__(why)
        self.code = code


ABORT_TEXT = {0x05040001: "command specifier not valid", 0x06010002: "read-only",
              0x06020000: "no such object", 0x06040041: "cannot be mapped",
              0x06040042: "PDO length exceeded", 0x06070010: "length mismatch",
              0x06090011: "no such sub-index", 0x06090030: "value out of range",
              0x08000022: "not allowed in current state", 0x06010001: "write-only"}


class Drive:
    def __init__(self, node, bus, args, rec):
        self.node, self.bus, self.args, self.rec = node, bus, args, rec
        self.upload = None  # a segmented upload in progress
        self.violations = rec["violations"]
        self.power_on()

    # ---- resets
    def power_on(self):
        self.reset_application()
        self.reset_communication()

    def reset_application(self):
        self.state = SOD                 # not ready -> switch on disabled on its own
        self.mode = 0
        self.max_torque = 1000
        self.target_torque = 0
        self.controlword = 0
        self.last_cw = 0
        self.error_code = 0
        self.qsa_since = None
        self.quick_stop_option = 2
        self.abort_connection_option = 1  # CiA 402's default: fault signal
        self.quick_stop_deceleration = 0   # 0x6085 [position units / s^2]; kept, the legs never move
        self.digital_outputs = [0, 0]      # 0x60FE sub 1 (physical outputs; bit 0 set brake), sub 2 (bit mask)

    def reset_communication(self):
        a = self.args
        n = self.node
        self.nmt = PREOP
        self.hb_ms = a.power_on_heartbeat_ms
        self.consumer = 0                # 0x1016 sub 1
        self.sync_cobid = 0x80
        self.sync_period_us = a.sync_period_us
        self.emcy_cobid = 0x80 + n
        valid = 0 if a.power_on_pdos == "valid" else 0x80000000
        # pre-defined style: RPDO1 cw; RPDO2 cw+mode; RPDO3 cw+torque; RPDO4 cw+max torque
        # TPDO1 sw; TPDO2 sw+mode display; TPDO3 sw+position; TPDO4 sw+velocity
        self.rpdo = []
        for k, maps in enumerate(([0x60400010], [0x60400010, 0x60600008],
                                  [0x60400010, 0x60710010], [0x60400010, 0x60720010])):
            self.rpdo.append({"cobid": (0x200 + 0x100 * k + n) | valid, "type": 255,
                              "map": maps + [0] * (8 - len(maps)), "count": len(maps)})
        self.tpdo = []
        for k, maps in enumerate(([0x60410010], [0x60410010, 0x60610008],
                                  [0x60410010, 0x60640020], [0x60410010, 0x606C0020])):
            self.tpdo.append({"cobid": (0x180 + 0x100 * k + n) | valid, "type": 1,
                              "map": maps + [0] * (8 - len(maps)), "count": len(maps),
                              "inhibit": 0, "event": 0})
        self.pending_rpdo = [None] * 4
        self.sync_count_node = 0
        self.hb_sync_count = 0
        self.hb_wall_next = time.monotonic() + self.hb_ms / 1000.0 if self.hb_ms else None
        self.syncs_without_rpdo = 0
        self.master_hb_syncs = None      # SYNCs since the master's last heartbeat (None: not armed)
        self.consumer_late_reported = False

    def boot_up(self):
        self.upload = None
        self.bus.send(0x700 + self.node, bytes([BOOTUP]))
        self.rec["bootups"] += 1

    # ---- dictionary
    def read(self, index, sub):
        """(value, size) or raise Abort."""
        n = self.node
        def only0(v, size):
            if sub != 0:
                raise Abort(0x06090011, "no sub-index")
            return v, size
        if index == 0x1000: return only0(DEVICE_TYPE, 4)
        if index == 0x1001: return only0(0x01 if self.error_code else 0, 1)
        if index == 0x1005: return only0(self.sync_cobid, 4)
        if index == 0x1006: return only0(self.sync_period_us, 4)
        if index == 0x1014: return only0(self.emcy_cobid, 4)
        if index == 0x1016:
            if sub == 0: return 1, 1
            if sub == 1: return self.consumer, 4
            raise Abort(0x06090011, "no sub-index")
        if index == 0x1017: return only0(self.hb_ms, 2)
        if index == 0x1018:
            vals = {0: (4, 1), 1: (0x00435041, 4), 2: (0x402, 4), 3: (0x00010000, 4), 4: (n, 4)}
            if sub in vals: return vals[sub]
            raise Abort(0x06090011, "no sub-index")
        if 0x1400 <= index <= 0x1403:
            p = self.rpdo[index - 0x1400]
            vals = {0: (2, 1), 1: (p["cobid"], 4), 2: (p["type"], 1)}
            if sub in vals: return vals[sub]
            raise Abort(0x06090011, "no sub-index")
        if 0x1800 <= index <= 0x1803:
            p = self.tpdo[index - 0x1800]
            vals = {0: (5, 1), 1: (p["cobid"], 4), 2: (p["type"], 1), 3: (p["inhibit"], 2),
                    5: (p["event"], 2)}
            if sub in vals: return vals[sub]
            raise Abort(0x06090011, "no sub-index")
        if 0x1600 <= index <= 0x1603 or 0x1A00 <= index <= 0x1A03:
            p = self.rpdo[index - 0x1600] if index < 0x1A00 else self.tpdo[index - 0x1A00]
            if sub == 0: return p["count"], 1
            if 1 <= sub <= 8: return p["map"][sub - 1], 4
            raise Abort(0x06090011, "no sub-index")
        if index == 0x603F: return only0(self.error_code, 2)
        if index == 0x6040: return only0(self.controlword, 2)
        if index == 0x6041: return only0(self.statusword(), 2)
        if index == 0x605A: return only0(self.quick_stop_option, 2)
        if index == 0x6007: return only0(self.abort_connection_option, 2)
        if index == 0x6085: return only0(self.quick_stop_deceleration, 4)
        if index == 0x6060: return only0(self.mode, 1)
        if index == 0x6061: return only0(self.mode, 1)
        if index == 0x6064: return only0(self.args.position[n - 1], 4)
        if index == 0x606C: return only0(0, 4)
        if index == 0x6071: return only0(self.target_torque, 2)
        if index == 0x6072: return only0(self.max_torque, 2)
        if index == 0x6076: return only0(RATED_TORQUE_MNM, 4)
        if index == 0x6077: return only0(self.torque_actual(), 2)
        if index == 0x6502: return only0(SUPPORTED_MODES, 4)
        if index == 0x60FE:
            if sub == 0: return 2, 1
            if sub in (1, 2): return self.digital_outputs[sub - 1], 4
            raise Abort(0x06090011, "no sub-index")
        raise Abort(0x06020000, "no such object")

    def write(self, index, sub, value, size):
        self.read(index, sub)            # existence (object, sub-index) first
        ro = {0x1000, 0x1001, 0x1018, 0x603F, 0x6041, 0x6061, 0x6064, 0x606C, 0x6076, 0x6077, 0x6502}
        if index in ro or (sub == 0 and (0x1400 <= index <= 0x1403 or 0x1800 <= index <= 0x1803
                                         or index == 0x1016 or index == 0x60FE)):
            raise Abort(0x06010002, "read-only")
        _, want = self.read(index, sub)
        if size is not None and size != want:
            raise Abort(0x06070010, f"length {size}, the object has {want}")
        value &= (1 << (8 * want)) - 1
        comm = 0x1400 <= index <= 0x1403 or 0x1800 <= index <= 0x1803 \
            or 0x1600 <= index <= 0x1603 or 0x1A00 <= index <= 0x1A03
        if comm and self.nmt == OPERATIONAL:
            raise Abort(0x08000022, "PDO parameter in NMT operational")
        if index == 0x1005:
            if value != 0x80:
                raise Abort(0x06090030, "this drive only consumes SYNC 0x080")
            self.sync_cobid = value
        elif index == 0x1006:
            self.sync_period_us = value
        elif index == 0x1014:
            self.emcy_cobid = value
        elif index == 0x1016:
            if (value >> 16) & 0xFF > 127:
                raise Abort(0x06090030, "consumer node > 127")
            self.consumer = value
            self.master_hb_syncs = None
        elif index == 0x1017:
            self.hb_ms = value
            self.hb_sync_count = 0
            self.hb_wall_next = time.monotonic() + value / 1000.0 if value else None
        elif 0x1400 <= index <= 0x1403 or 0x1800 <= index <= 0x1803:
            tx = index >= 0x1800
            p = (self.tpdo if tx else self.rpdo)[index & 3]
            if sub == 1:
                if value & 0x3FFFF800 or value & 0x20000000:
                    raise Abort(0x06090030, "29-bit or reserved COB-ID bits")
                was_valid = not p["cobid"] & 0x80000000
                now_valid = not value & 0x80000000
                if was_valid and now_valid and (value & 0x7FF) != (p["cobid"] & 0x7FF):
                    raise Abort(0x06090030, "COB-ID of a valid PDO changed")
                cid = value & 0x7FF
                if now_valid and (cid <= 0x7F or 0x101 <= cid <= 0x180 or 0x581 <= cid <= 0x5FF
                                  or 0x601 <= cid <= 0x67F or cid >= 0x6E0):   # CiA 301 restricted ids
                    raise Abort(0x06090030, f"restricted COB-ID 0x{cid:03X}")
                if now_valid:
                    self.check_mapping(p, tx, "made valid")
                p["cobid"] = value
            elif sub == 2:
                if not (value <= 240 or value in (254, 255)):
                    raise Abort(0x06090030, "transmission type")
                p["type"] = value
            elif sub == 3:
                if not p["cobid"] & 0x80000000:
                    raise Abort(0x08000022, "inhibit time of a valid TPDO")
                p["inhibit"] = value
            elif sub == 5:
                p["event"] = value
        elif 0x1600 <= index <= 0x1603 or 0x1A00 <= index <= 0x1A03:
            tx = index >= 0x1A00
            p = (self.tpdo if tx else self.rpdo)[index & 3]
            if not p["cobid"] & 0x80000000:
                raise Abort(0x08000022, "mapping written while the PDO is valid")
            if sub == 0:
                if value > 8:
                    raise Abort(0x06090030, "count > 8")
                bits = 0
                for k in range(value):
                    e = p["map"][k]
                    if e == 0 or not self.mappable(e, tx):
                        raise Abort(0x06040041, f"entry {k + 1} (0x{e:08X}) empty or not mappable")
                    bits += e & 0xFF
                if bits > 64:
                    raise Abort(0x06040042, "more than 64 bits")
                p["count"] = value
            else:
                if p["count"] != 0:
                    raise Abort(0x08000022, "entry written while the count is not 0")
                if not self.mappable(value, tx):
                    raise Abort(0x06040041, f"0x{value:08X} cannot be mapped")
                p["map"][sub - 1] = value
        elif index == 0x6040:
            self.controlword = value
        elif index == 0x605A:
            self.quick_stop_option = signed(value, 16)
        elif index == 0x6085:
            self.quick_stop_deceleration = value
        elif index == 0x6007:
            option = signed(value, 16)
            if option not in (0, 1, 2, 3):
                raise Abort(0x06090030, f"abort connection option {option} not supported")
            self.abort_connection_option = option
        elif index == 0x6060:
            mode = signed(value, 8)
            if mode not in (8, 9, 10):
                raise Abort(0x06090030, f"mode {mode} not supported")
            self.mode = mode
        elif index == 0x6071:
            self.target_torque = signed(value, 16)
        elif index == 0x6072:
            self.max_torque = value
        elif index == 0x60FE and sub in (1, 2):
            self.digital_outputs[sub - 1] = value

    def mappable(self, entry, tx):
        idx, sub, bits = entry >> 16, (entry >> 8) & 0xFF, entry & 0xFF
        m = MAPPABLE.get(idx)
        return m is not None and sub == 0 and bits == m[0] and (m[3] if tx else m[2])

    def check_mapping(self, p, tx, why):
        if p["count"] == 0:
            return
        bits = sum(p["map"][k] & 0xFF for k in range(p["count"]))
        if bits > 64:
            raise Abort(0x06040042, f"more than 64 bits ({why})")

    # ---- CiA 402
    def statusword(self):
        sw = STATUSWORD[self.state]
        if self.state == OE and self.mode == MODE_CST:
            sw |= 0x1000
        return sw

    def applied_torque(self):
        if self.state == OE and self.mode == MODE_CST:
            return max(-self.max_torque, min(self.max_torque, self.target_torque))
        return 0

    def torque_actual(self):
        return self.applied_torque()

    def apply_controlword(self, cw):
        prev = self.last_cw
        self.last_cw = cw
        s = self.state
        if s == FAULT:
            if cw & 0x80 and not prev & 0x80:
                self.state = SOD
                self.error_code = 0
            return
        shutdown = (cw & 0x87) == 0x06
        switch_on = (cw & 0x8F) == 0x07
        enable = (cw & 0x8F) == 0x0F
        disable_voltage = (cw & 0x82) == 0x00
        quick_stop = (cw & 0x86) == 0x02
        if cw & 0x80:
            return                       # fault reset outside fault: nothing
        new = s
        if s == SOD:
            if shutdown:
                new = RTSO
            elif switch_on or enable:
                self.ignored(cw)         # CiA 402: no such transition, the drive stays
        elif s == RTSO:
            if switch_on:
                new = SO
            elif enable:
                new = OE                 # transitions 3 + 4
            elif disable_voltage or quick_stop:
                new = SOD
        elif s == SO:
            if enable:
                new = OE
            elif shutdown:
                new = RTSO
            elif disable_voltage or quick_stop:
                new = SOD
        elif s == OE:
            if switch_on:
                new = SO
            elif shutdown:
                new = RTSO
            elif disable_voltage:
                new = SOD
            elif quick_stop:
                new = QSA
        elif s == QSA:
            if disable_voltage:
                new = SOD
            elif enable and self.quick_stop_option in (5, 6, 7, 8):
                new = OE
        if new != s:
            self.state = new
            self.qsa_since = self.sync_count_node if new == QSA else None
            states = self.rec["states"]
            if not states or states[-1] != new:
                states.append(new)

    # ---- frames
    def on_nmt(self, cmd):
        if cmd == 0x01:
            self.nmt = OPERATIONAL
        elif cmd == 0x02:
            self.nmt = STOPPED
        elif cmd == 0x80:
            self.nmt = PREOP
        elif cmd in (0x81, 0x82):
            if cmd == 0x81:
                self.reset_application()
            self.reset_communication()
            self.boot_up()
            self.nmt = PREOP

    def next_seq(self):
        """Order of SDO requests over reads and writes together."""
        self.rec["sdo_requests"] += 1
        return self.rec["sdo_requests"]

    def on_sdo(self, data):
        if self.nmt == STOPPED:
            return
        if len(data) != 8:
            self.violation(f"SDO request of {len(data)} bytes (CiA 301: 8)")
            return
        cmd = data[0]
        ccs = cmd >> 5
        index = data[1] | (data[2] << 8)
        sub = data[3]
        mux = data[1:4]
        if ccs == 4:
            self.rec["sdo_aborts_from_master"].append(
                {"index": index, "sub": sub, "code": int.from_bytes(data[4:8], "little")})
            return
        if ccs != 3:
            self.upload = None           # any other request ends a segmented upload
        try:
            if ccs == 3:                 # upload segment request (CiA 301 7.2.4.3.6)
                if self.upload is None or cmd & 0x0F:
                    raise Abort(0x05040001, "upload segment request without an upload in progress")
                toggle = (cmd >> 4) & 1
                if toggle != self.upload["toggle"]:
                    self.upload = None
                    raise Abort(0x05030000, "toggle bit not alternated")
                chunk = self.upload["data"][self.upload["offset"]:self.upload["offset"] + 7]
                self.upload["offset"] += len(chunk)
                last = self.upload["offset"] >= len(self.upload["data"])
                self.bus.send(0x580 + self.node, bytes([(toggle << 4) | ((7 - len(chunk)) << 1) | int(last)])
                              + chunk + bytes(7 - len(chunk)))
                self.upload = None if last else {**self.upload, "toggle": toggle ^ 1}
                self.rec["segments_sent"] += 1
            elif ccs == 2 and index == 0x1008:  # device name: a visible string, by segmented upload
                if sub != 0:
                    raise Abort(0x06090011, "no sub-index")
                name = DEVICE_NAME
                self.rec["sdo_reads"].append({"index": "0x1008", "sub": 0, "value": name.decode(),
                                              "seq": self.next_seq()})
                self.upload = {"data": name, "offset": 0, "toggle": 0}
                # scs 2, e = 0, s = 1: the length in bytes 4..7.
                self.bus.send(0x580 + self.node, bytes([0x41]) + mux + le(len(name), 4))
            elif ccs == 2:               # initiate upload
                value, size = self.read(index, sub)
                self.rec["sdo_reads"].append({"index": f"0x{index:04X}", "sub": sub, "value": value,
                                              "seq": self.next_seq()})
                self.bus.send(0x580 + self.node, bytes([0x43 | ((4 - size) << 2)]) + mux + le(value, size)
                              + bytes(4 - size))
            elif ccs == 1:               # initiate download
                if not cmd & 0x02:
                    raise Abort(0x05040001, "segmented download not supported")
                size = 4 - ((cmd >> 2) & 3) if cmd & 0x01 else None
                raw = data[4:4 + (size or 4)]
                if size is not None and any(data[4 + size:8]):
                    self.violation(f"SDO download 0x{index:04X}:{sub} has non-zero bytes past its size")
                value = int.from_bytes(raw, "little")
                entry = {"index": f"0x{index:04X}", "sub": sub, "value": value, "size": size,
                         "sync": self.sync_count_node, "nmt": self.nmt, "seq": self.next_seq()}
                self.rec["sdo_writes"].append(entry)
                self.write(index, sub, value, size)
                self.bus.send(0x580 + self.node, bytes([0x60]) + mux + bytes(4))
            else:
                raise Abort(0x05040001, f"command specifier {ccs} (block/segment) not supported")
        except Abort as a:
            self.rec["sdo_aborts_sent"].append({"index": f"0x{index:04X}", "sub": sub,
                                                "code": f"0x{a.code:08X}", "why": str(a)})
            if ccs == 1 and self.rec["sdo_writes"] and self.rec["sdo_writes"][-1]["index"] == f"0x{index:04X}":
                self.rec["sdo_writes"][-1]["aborted"] = f"0x{a.code:08X}"
            self.violation(f"SDO 0x{index:04X}:{sub} (cmd 0x{cmd:02X}) aborted 0x{a.code:08X} "
                           f"{ABORT_TEXT.get(a.code, '')}: {a}")
            self.bus.send(0x580 + self.node, bytes([0x80]) + mux + le(a.code, 4))

    def on_rpdo(self, k, data):
        if self.nmt != OPERATIONAL:
            return
        p = self.rpdo[k]
        need = sum(p["map"][i] & 0xFF for i in range(p["count"])) // 8
        if len(data) < need:
            self.violation(f"RPDO{k + 1} of {len(data)} bytes, the mapping needs {need} (EMCY 0x8210)")
            return
        if p["type"] <= 240:
            self.pending_rpdo[k] = data
        else:
            self.unpack_rpdo(p, data)
        self.rec["rpdos"] += 1

    def unpack_rpdo(self, p, data):
        off = 0
        for i in range(p["count"]):
            e = p["map"][i]
            idx, bits = e >> 16, e & 0xFF
            raw = int.from_bytes(data[off:off + bits // 8], "little")
            off += bits // 8
            if idx == 0x6040:
                self.controlword = raw
            elif idx == 0x6071:
                self.target_torque = signed(raw, 16)
            elif idx == 0x6060:
                m = signed(raw, 8)
                if m in (8, 9, 10):
                    self.mode = m
            elif idx == 0x6072:
                self.max_torque = raw

    def on_master_heartbeat(self):
        if self.consumer and (self.consumer >> 16) & 0xFF:
            self.master_hb_syncs = 0

    def on_sync(self, sync_wall_fresh):
        self.sync_count_node += 1
        r = self.rec
        if self.nmt == OPERATIONAL:
            got = False
            for k in range(4):
                if self.pending_rpdo[k] is not None:
                    self.unpack_rpdo(self.rpdo[k], self.pending_rpdo[k])
                    self.pending_rpdo[k] = None
                    got = True
            if self.state == OE:
                self.syncs_without_rpdo = 0 if got else self.syncs_without_rpdo + 1
                if self.syncs_without_rpdo == 5:
                    self.violation(f"5 SYNCs without RPDO while operation enabled (SYNC {self.sync_count_node})")
            # quick stop active -> switch on disabled once stopped (0x605A = 2; at rest already)
            if self.state == QSA and self.quick_stop_option in (1, 2, 3, 4) and \
                    self.qsa_since is not None and self.sync_count_node > self.qsa_since:
                self.state = SOD
                r["states"].append(SOD)
            self.apply_controlword(self.controlword)
            runs = r["controlwords"]
            if runs and runs[-1][0] == self.controlword:
                runs[-1][1] += 1
            else:
                runs.append([self.controlword, 1])
            if self.state == OE:
                r["enabled_syncs"] += 1
                t = abs(self.target_torque)
                r["max_abs_target_torque_enabled"] = max(r["max_abs_target_torque_enabled"], t)
                if self.target_torque != 0:
                    r["nonzero_torque_syncs_enabled"] += 1
            # TPDOs, sampled now
            for k, p in enumerate(self.tpdo):
                if p["cobid"] & 0x80000000 or p["count"] == 0:
                    continue
                t = p["type"]
                if 1 <= t <= 240 and self.sync_count_node % t != 0:
                    continue
                if t in (254, 255) and k > 0:
                    pass                 # event-driven: sent at SYNC too (nothing changes between SYNCs)
                self.bus.send((p["cobid"] & 0x7FF), self.pack_tpdo(p))
                r["tpdos"][k] += 1
        # heartbeat producer, in SYNC periods while SYNCs come
        if self.hb_ms:
            period = max(1, round(self.hb_ms * 1000 / max(1, self.sync_period_us)))
            self.hb_sync_count += 1
            if self.hb_sync_count >= period:
                self.hb_sync_count = 0
                self.heartbeat()
            self.hb_wall_next = time.monotonic() + self.hb_ms / 1000.0
        # master heartbeat consumer, in SYNC periods
        if self.master_hb_syncs is not None:
            self.master_hb_syncs += 1
            limit = (self.consumer & 0xFFFF) * 1000 / max(1, self.sync_period_us)
            if self.master_hb_syncs > limit and not self.consumer_late_reported:
                self.consumer_late_reported = True
                self.violation(f"master heartbeat {self.master_hb_syncs} SYNC periods late, 0x1016 allows "
                               f"{self.consumer & 0xFFFF} ms (SYNC {self.sync_count_node})")

    def pack_tpdo(self, p):
        out = b""
        for i in range(p["count"]):
            e = p["map"][i]
            v, size = self.read(e >> 16, (e >> 8) & 0xFF)
            out += le(v, (e & 0xFF) // 8)
        return out

    def heartbeat(self):
        self.bus.send(0x700 + self.node, bytes([self.nmt]))
        self.rec["heartbeats_sent"] += 1

    def wall_tick(self, now, syncs_stale):
        if self.hb_ms and self.hb_wall_next is not None and syncs_stale and now >= self.hb_wall_next:
            self.hb_wall_next = now + self.hb_ms / 1000.0
            self.heartbeat()

    def ignored(self, cw):
        ign = self.rec["ignored_controlwords"]
        item = f"0x{cw:04X} in {self.state}"
        if item not in ign:
            ign.append(item)

    def violation(self, text):
        msg = f"node {self.node} (bus {self.bus.index}): {text}"
        self.violations.append(msg)
        print(f"cia402_peer: violation: {msg}", file=sys.stderr, flush=True)


# --------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bus", action="append", required=True, help="DIR of a udp: bus (repeatable: bus 0, 1, ...)")
    ap.add_argument("--leg-bus", default="", help="bus index per node 1..6, e.g. 0,0,0,1,1,1 (default: even split)")
    ap.add_argument("--out", required=True, help="JSON summary file")
    ap.add_argument("--timeout", type=float, default=120.0, help="[s] wall-clock limit (exit 3)")
    ap.add_argument("--exit-after-idle", type=float, default=0.0,
                    help="[s] exit 0 after this long without a frame once the master was seen (0 = never)")
    ap.add_argument("--position-counts", default="8269557",
                    help="the constant 0x6064: one number for every drive or six, comma-separated (node 1..6)")
    ap.add_argument("--sync-period-us", type=int, default=1000, help="power-on 0x1006 (the master may write it)")
    ap.add_argument("--power-on-heartbeat-ms", type=int, default=0, help="power-on 0x1017 (0 = off)")
    ap.add_argument("--power-on-pdos", choices=("valid", "invalid"), default="valid")
    ap.add_argument("--master-node", type=int, default=127)
    ap.add_argument("--ready-file", default="", help="touched once every bus is open")
    a = ap.parse_args()

    nb = len(a.bus)
    try:
        a.position = [int(x, 0) for x in a.position_counts.split(",")]
        if len(a.position) == 1:
            a.position *= 6
        if len(a.position) != 6 or any(not -2**31 <= x < 2**31 for x in a.position):
            raise ValueError
    except ValueError:
        print("cia402_peer: --position-counts needs one or six 32-bit integers", file=sys.stderr)
        return 2
    if a.leg_bus:
        leg_bus = [int(x) for x in a.leg_bus.split(",")]
        if len(leg_bus) != 6 or any(not 0 <= b < nb for b in leg_bus):
            print("cia402_peer: --leg-bus needs six indices into --bus", file=sys.stderr)
            return 2
    else:
        per = 6 // nb
        leg_bus = [min(i // per, nb - 1) for i in range(6)]

    def log(text):
        print(f"cia402_peer: {text}", file=sys.stderr, flush=True)

    buses = [Bus(i, d, log) for i, d in enumerate(a.bus)]
    violations = []
    summary = {"position_counts": a.position, "leg_bus": leg_bus, "buses": a.bus,
               "power_on_pdos": a.power_on_pdos, "nmt": [], "violations": violations, "nodes": {},
               "bus_stats": []}
    drives = {}                          # (bus, node) -> Drive
    for i in range(6):
        node = i + 1
        rec = {"bus": leg_bus[i], "sdo_writes": [], "sdo_reads": [], "sdo_aborts_sent": [],
               "sdo_aborts_from_master": [], "controlwords": [], "ignored_controlwords": [], "states": [SOD],
               "max_abs_target_torque_enabled": 0, "nonzero_torque_syncs_enabled": 0, "enabled_syncs": 0,
               "tpdos": [0, 0, 0, 0], "rpdos": 0, "sdo_requests": 0, "segments_sent": 0, "heartbeats_sent": 0, "bootups": 0, "violations": violations}
        d = Drive(node, buses[leg_bus[i]], a, rec)
        drives[(leg_bus[i], node)] = d
        summary["nodes"][str(node)] = rec
    syncs = [0] * nb
    master_hb = [{"count": 0, "max_gap_syncs": 0, "last_sync": None} for _ in range(nb)]
    for d in drives.values():
        d.boot_up()                      # power-on boot-up (nobody may be listening yet)
    if a.ready_file:
        with open(a.ready_file, "w") as f:
            f.write(f"{os.getpid()}\n")
    log("ready: " + "; ".join(f"bus {b.index} {b.dir} (nodes {','.join(str(n) for (bi, n) in drives if bi == b.index)})"
                              for b in buses))

    stop = {"why": None}
    def on_signal(sig, _frame):
        stop["why"] = signal.Signals(sig).name
    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)

    start = time.monotonic()
    last_frame = None
    last_sync_wall = None
    exit_code = 0
    poll = select.poll()
    fdmap = {}
    for b in buses:
        poll.register(b.fs.fileno(), select.POLLIN)
        poll.register(b.hs.fileno(), select.POLLIN)
        fdmap[b.fs.fileno()] = b
        fdmap[b.hs.fileno()] = b
    while stop["why"] is None:
        now = time.monotonic()
        if now - start > a.timeout:
            stop["why"] = "timeout"
            exit_code = 3
            break
        if a.exit_after_idle and last_frame is not None and now - last_frame > a.exit_after_idle:
            stop["why"] = "idle"
            break
        pend = any(b.pending() for b in buses)
        try:
            events = poll.poll(1 if pend else 5)
        except InterruptedError:
            continue
        for b in buses:
            b.poll_hello()
            while True:
                fr = b.recv()
                if fr is None:
                    break
                last_frame = time.monotonic()
                cid, data = fr
                if cid == 0x000:
                    if len(data) != 2:
                        violations.append(f"bus {b.index}: NMT frame of {len(data)} bytes")
                        continue
                    cmd, target = data[0], data[1]
                    summary["nmt"].append({"cmd": f"0x{cmd:02X}", "name": NMT_NAMES.get(cmd, "?"),
                                           "node": target, "bus": b.index, "sync": syncs[b.index]})
                    if cmd not in NMT_NAMES:
                        violations.append(f"bus {b.index}: unknown NMT command 0x{cmd:02X}")
                        continue
                    for (bi, n), d in drives.items():
                        if bi == b.index and target in (0, n):
                            d.on_nmt(cmd)
                elif cid == 0x080:
                    syncs[b.index] += 1
                    last_sync_wall = last_frame
                    for (bi, n), d in drives.items():
                        if bi == b.index:
                            d.on_sync(True)
                elif cid == 0x700 + a.master_node:
                    h = master_hb[b.index]
                    h["count"] += 1
                    if h["last_sync"] is not None:
                        h["max_gap_syncs"] = max(h["max_gap_syncs"], syncs[b.index] - h["last_sync"])
                    h["last_sync"] = syncs[b.index]
                    for (bi, n), d in drives.items():
                        if bi == b.index:
                            d.on_master_heartbeat()
                else:
                    fn, node = cid & 0x780, cid & 0x7F
                    d = drives.get((b.index, node))
                    if d is None:
                        continue
                    if fn == 0x600:
                        d.on_sdo(data)
                    elif fn in (0x200, 0x300, 0x400, 0x500):
                        k = (fn - 0x200) >> 8
                        if not d.rpdo[k]["cobid"] & 0x80000000 and (d.rpdo[k]["cobid"] & 0x7FF) == cid:
                            d.on_rpdo(k, data)
            b.flush()
        now = time.monotonic()
        stale = last_sync_wall is None or now - last_sync_wall > 1.1
        for d in drives.values():
            d.wall_tick(now, stale)

    summary["exit_reason"] = stop["why"]
    summary["wall_s"] = round(time.monotonic() - start, 3)
    summary["syncs"] = syncs
    summary["master_heartbeats"] = master_hb
    for b in buses:
        b.flush()
        summary["bus_stats"].append({"sent": b.sent, "received": b.received, "malformed": b.malformed,
                                     "busy": b.busy, "dropped": b.dropped})
    for n, d in ((d.node, d) for d in drives.values()):
        rec = summary["nodes"][str(n)]
        del rec["violations"]
        rec["final"] = {"nmt": d.nmt, "state": d.state, "mode": d.mode, "0x1017": d.hb_ms,
                        "0x1016.1": d.consumer, "0x6072": d.max_torque,
                        "rpdo": [{"cobid": p["cobid"], "type": p["type"], "map": p["map"][:p["count"]]}
                                 for p in d.rpdo],
                        "tpdo": [{"cobid": p["cobid"], "type": p["type"], "map": p["map"][:p["count"]]}
                                 for p in d.tpdo]}
    # self-checks that need the whole run
    for (bi, n), d in drives.items():
        rec = summary["nodes"][str(n)]
        if rec["rpdos"] and not any(e["name"] == "start" for e in summary["nmt"]
                                    if e["bus"] == bi and e["node"] in (0, n)):
            violations.append(f"node {n}: PDOs without NMT start")
    if any(b.malformed for b in buses):
        violations.append("malformed datagrams on the bus: " + ", ".join(str(b.malformed) for b in buses))
    summary["ok"] = not violations
    tmp = a.out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=1)
    os.replace(tmp, a.out)
    for b in buses:
        b.close()
    log(f"exit ({stop['why']}): SYNCs {syncs}, master heartbeats {[h['count'] for h in master_hb]}, "
        f"violations {len(violations)}")
    if exit_code:
        log(f"timeout: {a.timeout} s of wall time")
        return exit_code
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
