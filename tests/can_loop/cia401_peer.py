#!/usr/bin/env python3
"""CiA 401 generic I/O modules (8-bit digital input and output groups) on a
CAN bus, written from the specifications, not from the project's C++: the
safety lines' module of issue 25 (the protocol both the master and
stewart-drive-sim implement, docs/can-backend.md), CiA 301 as summarised in
../shared/docs/canopen-cia402.md, CiA 401's objects 0x6000 / 0x6200. A peer
that cannot agree with the master, or with stewart-drive-sim's module, by
construction. Standard library only; on the user-space bus (udp:DIR, the
transport of cia402_peer.py, the wire format of
drivers/can/include/stewart/can/bus_record.hpp) or on SocketCAN
(socketcan:IFNAME or IFNAME: the vcan guest, Python's own AF_CAN socket, so
no python3-can import to wait for under TCG).

What a module does (one Python object per node, --module BUS:NODE[:IN[:OUT]]):
  NMT        0x81 reset node / 0x82 reset communication -> boot-up 0x700+n [00],
             pre-operational; 0x01 start, 0x02 stop, 0x80 pre-operational.
             SDO in pre-operational and operational, PDOs in operational only,
             no EMCY in stopped.
  SDO        expedited upload/download server on 0x600+n -> 0x580+n; 0x1008
             (device name) by segmented upload; CiA 301's PDO rules (mapping
             and inhibit time only while the PDO does not exist, bit 31; a
             mapping entry only while the count is 0; 0x06040041 for what
             cannot be mapped, 0x06040042 beyond 64 bits); unknown object
             0x06020000, sub-index 0x06090011, read-only 0x06010002, length
             0x06070010; segmented download and block transfers 0x05040001.
  Objects    0x1000 = 0x000F0191 (CiA 401, digital inputs and outputs),
             0x1001, 0x1005 (0x80 only), 0x1006, 0x1008, 0x1014, 0x1016 sub 1,
             0x1017 (power-on --heartbeat-ms, default 0 = off: the master's
             write starts it), 0x1018, the PDO objects 0x1400..3, 0x1600..3,
             0x1800..3, 0x1A00..3; 0x6000 sub 0 = input groups, sub 1..N the
             inputs (a bit is 1 while its circuit is closed; all closed at
             power-on); 0x6200 sub 0 = output groups, sub 1..N the outputs
             (absent with no output groups).
  PDOs       power-on as CiA 401 pre-defines them: TPDO1 = the input groups,
             RPDO1 = the output groups, both type 255; the rest do not exist.
             TPDO types 1..240 every n-th SYNC; 254/255 at NMT start, on a
             change of their data once the inhibit time (100 us units) since
             the last has passed, and at the event timer (ms) while
             unchanged. RPDO types 0..240 applied at the next SYNC, 254/255
             on reception.
  Heartbeat  producer 0x1017; consumer 0x1016 sub 1 (armed by the first
             heartbeat of that node): when the master's heartbeat is late,
             EMCY 0x8130, error register 0x11, every output to 0 and RPDOs
             are not applied until it is back (then EMCY 0x0000). Outputs
             are 0 at power-on, after every reset and on leaving operational.
  Time       the modules' clock: the wall clock before the first SYNC and
             after --sync-idle (1.1 s) without one; while SYNCs come, one SYNC period
             (0x1006, else --sync-period-us) per SYNC (the lockstep run:
             module time = SYNC count, as the master's loop time). Every
             timer (heartbeats, the consumer, event timers, the knobs) runs
             on it.
  Knobs      --fault io-input@S:NODE:GROUP.BIT[:LEVEL] (the line reads LEVEL,
             default 0: opened), --fault io-silent@S:NODE (the module sends
             nothing from then on; at 0 not even its boot-up), S seconds of
             module time since the first SYNC (0: at start).

The JSON record (--out): per module its boot-ups, NMT commands, SDO writes,
every output change (module time, SYNC count, value, cause), TPDOs sent,
EMCYs; the protocol violations it saw (an SDO request that is not 8 bytes or
that it had to abort, an RPDO shorter than its mapping, PDOs before NMT
start); "ok". Exit: on SIGTERM/SIGINT (the normal end), after
--exit-after-idle S without a frame once the master was seen, or at
--timeout S of wall time (exit 3). 0 = no violation, 1 = violations, 2 = usage.
"""
import argparse
import errno
import json
import os
import select
import signal
import socket
import struct
import sys
import time
from collections import deque

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cia402_peer import Bus as UdpBus  # noqa: E402  the user-space bus's wire format (no CANopen in it)

BOOTUP, STOPPED, OPERATIONAL, PREOP = 0x00, 0x04, 0x05, 0x7F
NMT_NAMES = {0x01: "start", 0x02: "stop", 0x80: "enter-pre-operational",
             0x81: "reset-node", 0x82: "reset-communication"}
DEVICE_TYPE = 0x000F0191          # CiA 401 (0x0191), digital inputs (bit 16) and outputs (bit 17), 0x000F
DEVICE_NAME = b"CiA 401 test peer (Python)"
VENDOR, PRODUCT, REVISION = 0x00435041, 0x401, 0x00010000
INVALID = 0x80000000


def le(value, size):
    return int(value & ((1 << (8 * size)) - 1)).to_bytes(size, "little")


class Abort(Exception):
    def __init__(self, code, why):
        super().__init__(why)
        self.code = code


# --------------------------------------------------------------------------
# SocketCAN (the vcan guest): struct can_frame = u32 id, u8 dlc, 3 pad, 8 data

CAN_EFF_FLAG, CAN_RTR_FLAG, CAN_ERR_FLAG = 0x80000000, 0x40000000, 0x20000000


class SocketCanBus:
    FMT = "=IB3x8s"

    def __init__(self, index, ifname, log):
        self.index, self.log = index, log
        self.fs = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        self.fs.bind((ifname,))
        self.fs.setblocking(False)
        self.hs = None
        self.queue = deque()
        self.sent = self.received = self.malformed = self.busy = self.dropped = 0

    def poll_hello(self):
        pass

    def recv(self):
        while True:
            try:
                data = self.fs.recv(16)
            except BlockingIOError:
                return None
            if len(data) != 16:
                self.malformed += 1
                continue
            can_id, dlc, payload = struct.unpack(self.FMT, data)
            self.received += 1
            if can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG) or dlc > 8:
                continue
            return can_id & 0x7FF, payload[:dlc]

    def send(self, can_id, payload=b""):
        if len(self.queue) >= 256:
            self.queue.popleft()
            self.dropped += 1
        self.queue.append(struct.pack(self.FMT, can_id, len(payload), payload.ljust(8, b"\0")))
        self.flush()
        self.sent += 1

    def flush(self):
        while self.queue:
            try:
                self.fs.send(self.queue[0])
                self.queue.popleft()
            except BlockingIOError:
                self.busy += 1
                return
            except OSError as e:
                if e.errno in (errno.ENOBUFS, errno.EAGAIN):
                    self.busy += 1
                    return
                raise

    def pending(self):
        return bool(self.queue)

    def close(self):
        self.fs.close()


def open_bus(index, spec, log):
    if spec.startswith("udp:"):
        return UdpBus(index, spec[4:], log)
    return SocketCanBus(index, spec[len("socketcan:"):] if spec.startswith("socketcan:") else spec, log)


# --------------------------------------------------------------------------
# The modules' clock

class Clock:
    def __init__(self, period_s, idle_wall):
        self.default_period = period_s
        self.idle_wall = idle_wall
        self.now = 0.0
        self.first_sync = None       # clock at the first SYNC
        self.last_sync_wall = None
        self.wall = time.monotonic()
        self.syncs = 0

    def wall_step(self):
        w = time.monotonic()
        if self.last_sync_wall is None or w - self.last_sync_wall > self.idle_wall:
            self.now += w - self.wall
        self.wall = w

    def sync(self, period_s):
        self.wall_step()
        if self.first_sync is None:
            self.first_sync = self.now
        else:
            self.now += period_s or self.default_period
        self.syncs += 1
        self.last_sync_wall = self.wall

    def since_first_sync(self):
        return None if self.first_sync is None else self.now - self.first_sync


# --------------------------------------------------------------------------
# One module

class Module:
    def __init__(self, node, bus, n_in, n_out, args, clock, rec, violations):
        self.node, self.bus, self.n_in, self.n_out = node, bus, n_in, n_out
        self.args, self.clock, self.rec, self.violations = args, clock, rec, violations
        self.inputs = [0xFF] * n_in   # every line closed: healthy
        self.outputs = [0] * n_out
        self.silent = False
        self.upload = None
        self.master_lost = False

    # ---- resets
    def power_on(self):
        self.reset_application()
        self.reset_communication()

    def reset_application(self):
        self.set_outputs([0] * self.n_out, "reset")

    def reset_communication(self):
        n = self.node
        self.nmt = PREOP
        self.hb_ms = self.args.heartbeat_ms
        self.hb_next = self.clock.now + self.hb_ms / 1000.0
        self.consumer = 0
        self.sync_cobid = 0x80
        self.sync_period_us = 0
        self.master_seen = None
        self.master_lost = False
        self.error_register = 0
        self.upload = None
        self.rpdo, self.tpdo = [], []
        for k in range(4):
            self.rpdo.append({"cobid": (0x200 + 0x100 * k + n) | INVALID, "type": 255, "map": [0] * 8, "count": 0,
                              "pending": None})
            self.tpdo.append({"cobid": (0x180 + 0x100 * k + n) | INVALID, "type": 255, "map": [0] * 8, "count": 0,
                              "inhibit": 0, "event": 0, "last": None, "at": 0.0, "syncs": 0})
        # CiA 401's pre-defined PDOs
        t = self.tpdo[0]
        t["cobid"] = 0x180 + n
        for g in range(self.n_in):
            t["map"][g] = (0x6000 << 16) | ((g + 1) << 8) | 8
        t["count"] = self.n_in
        r = self.rpdo[0]
        if self.n_out:
            r["cobid"] = 0x200 + n
            for g in range(self.n_out):
                r["map"][g] = (0x6200 << 16) | ((g + 1) << 8) | 8
            r["count"] = self.n_out
        self.boot_up()

    def boot_up(self):
        self.send(0x700 + self.node, bytes([BOOTUP]))
        self.rec["bootups"] += 1

    # ---- outputs
    def set_outputs(self, values, cause):
        if values == self.outputs:
            return
        self.outputs = list(values)
        self.rec["outputs"].append({"t": round(self.clock.now, 6), "sync": self.clock.syncs,
                                    "value": self.outputs_hex(), "cause": cause})

    def outputs_hex(self):
        v = 0
        for g in reversed(self.outputs):
            v = (v << 8) | g
        return f"0x{v:0{2 * self.n_out}X}" if self.n_out else "0x"

    # ---- dictionary
    def entry_info(self, index, sub):
        """(size, writable, mappable: None / 'rpdo' / 'tpdo') or raise Abort."""
        def only0(size, rw, m=None):
            if sub != 0:
                raise Abort(0x06090011, "no sub-index")
            return size, rw, m
        if index == 0x1000: return only0(4, False)
        if index == 0x1001: return only0(1, False, "tpdo")
        if index in (0x1005, 0x1006): return only0(4, True)
        if index == 0x1014: return only0(4, False)
        if index == 0x1016:
            if sub == 0: return 1, False, None
            if sub == 1: return 4, True, None
            raise Abort(0x06090011, "no sub-index")
        if index == 0x1017: return only0(2, True)
        if index == 0x1018:
            if sub == 0: return 1, False, None
            if 1 <= sub <= 4: return 4, False, None
            raise Abort(0x06090011, "no sub-index")
        if 0x1400 <= index <= 0x1403:
            if sub == 0: return 1, False, None
            if sub == 1: return 4, True, None
            if sub == 2: return 1, True, None
            raise Abort(0x06090011, "no sub-index")
        if 0x1800 <= index <= 0x1803:
            if sub == 0: return 1, False, None
            if sub == 1: return 4, True, None
            if sub == 2: return 1, True, None
            if sub in (3, 5): return 2, True, None
            raise Abort(0x06090011, "no sub-index")
        if 0x1600 <= index <= 0x1603 or 0x1A00 <= index <= 0x1A03:
            if sub == 0: return 1, True, None
            if 1 <= sub <= 8: return 4, True, None
            raise Abort(0x06090011, "no sub-index")
        if index == 0x6000:
            if sub == 0: return 1, False, None
            if 1 <= sub <= self.n_in: return 1, False, "tpdo"
            raise Abort(0x06090011, "no sub-index")
        if index == 0x6200 and self.n_out:
            if sub == 0: return 1, False, None
            if 1 <= sub <= self.n_out: return 1, True, "rpdo"
            raise Abort(0x06090011, "no sub-index")
        raise Abort(0x06020000, "no such object")

    def read(self, index, sub):
        size, _, _ = self.entry_info(index, sub)
        n = self.node
        if index == 0x1000: v = DEVICE_TYPE
        elif index == 0x1001: v = self.error_register
        elif index == 0x1005: v = self.sync_cobid
        elif index == 0x1006: v = self.sync_period_us
        elif index == 0x1014: v = 0x80 + n
        elif index == 0x1016: v = 1 if sub == 0 else self.consumer
        elif index == 0x1017: v = self.hb_ms
        elif index == 0x1018: v = [4, VENDOR, PRODUCT, REVISION, n][sub]
        elif 0x1400 <= index <= 0x1403:
            p = self.rpdo[index - 0x1400]
            v = [2, p["cobid"], p["type"]][sub]
        elif 0x1800 <= index <= 0x1803:
            p = self.tpdo[index - 0x1800]
            v = {0: 5, 1: p["cobid"], 2: p["type"], 3: p["inhibit"], 5: p["event"]}[sub]
        elif 0x1600 <= index <= 0x1603 or 0x1A00 <= index <= 0x1A03:
            p = (self.rpdo if index < 0x1A00 else self.tpdo)[index & 0x3]
            v = p["count"] if sub == 0 else p["map"][sub - 1]
        elif index == 0x6000: v = self.n_in if sub == 0 else self.inputs[sub - 1]
        else: v = self.n_out if sub == 0 else self.outputs[sub - 1]
        return v, size

    def mappable(self, entry, kind):
        index, sub, bits = entry >> 16, (entry >> 8) & 0xFF, entry & 0xFF
        try:
            size, _, m = self.entry_info(index, sub)
        except Abort:
            return False
        return m == kind and bits == 8 * size

    def write(self, index, sub, value, size):
        osize, rw, _ = self.entry_info(index, sub)
        if not rw:
            raise Abort(0x06010002, "read-only")
        if size is not None and size != osize:
            raise Abort(0x06070010, f"{size} bytes for a {osize}-byte object")
        value &= (1 << (8 * osize)) - 1
        if index == 0x1005:
            if value != 0x80:
                raise Abort(0x06090030, "this module consumes SYNC 0x080 only")
            self.sync_cobid = value
        elif index == 0x1006:
            self.sync_period_us = value
        elif index == 0x1016:
            if value >> 24 or (value >> 16) & 0xFF > 127:
                raise Abort(0x06090030, "consumer entry: node 1..127")
            self.consumer = value
            self.master_seen = None          # armed again by the next heartbeat
        elif index == 0x1017:
            self.hb_ms = value
            self.hb_next = self.clock.now + value / 1000.0
        elif 0x1400 <= index <= 0x1403 or 0x1800 <= index <= 0x1803:
            p = (self.rpdo if index < 0x1800 else self.tpdo)[index & 0x3]
            exists = not p["cobid"] & INVALID
            if sub == 1:
                if value & 0x20000000:
                    raise Abort(0x06090030, "29-bit COB-ID")
                if exists and not value & INVALID and (value & 0x7FF) != (p["cobid"] & 0x7FF):
                    raise Abort(0x06090030, "COB-ID of an existing PDO changed")
                cob = value & 0x7FF
                if not value & INVALID and (cob <= 0x80 or 0x581 <= cob <= 0x5FF or 0x601 <= cob <= 0x67F or cob >= 0x701):
                    raise Abort(0x06090030, f"restricted COB-ID 0x{cob:03X}")
                p["cobid"] = value
                if index >= 0x1800:
                    p["last"], p["syncs"] = None, 0   # (re)created: sent at the next chance
            elif sub == 2:
                if 241 <= value <= 253:
                    raise Abort(0x06090030, f"transmission type {value} (0..240, 254, 255)")
                p["type"] = value
            elif sub == 3:
                if exists:
                    raise Abort(0x08000022, "inhibit time of an existing PDO")
                p["inhibit"] = value
            else:
                p["event"] = value
        elif 0x1600 <= index <= 0x1603 or 0x1A00 <= index <= 0x1A03:
            kind = "rpdo" if index < 0x1A00 else "tpdo"
            p = (self.rpdo if kind == "rpdo" else self.tpdo)[index & 0x3]
            if not p["cobid"] & INVALID:
                raise Abort(0x08000022, "mapping of an existing PDO")
            if sub == 0:
                if value > 8:
                    raise Abort(0x06090030, "more than 8 entries")
                if any(not self.mappable(p["map"][i], kind) for i in range(value)):
                    raise Abort(0x06040041, "an entry cannot be mapped")
                if sum(p["map"][i] & 0xFF for i in range(value)) > 64:
                    raise Abort(0x06040042, "more than 64 bits")
                p["count"] = value
            else:
                if p["count"]:
                    raise Abort(0x08000022, "mapping entry while the count is not 0")
                if value and not self.mappable(value, kind):
                    raise Abort(0x06040041, f"0x{value:08X} cannot be mapped into an {kind.upper()}")
                p["map"][sub - 1] = value
        elif index == 0x6200:
            if self.master_lost:
                raise Abort(0x08000022, "outputs held at 0: the master's heartbeat is lost")
            outs = list(self.outputs)
            outs[sub - 1] = value
            self.set_outputs(outs, "sdo")

    # ---- frames in
    def on_frame(self, can_id, data):
        n = self.node
        if can_id == 0x600 + n:
            self.on_sdo(data)
        elif self.nmt == OPERATIONAL and any(not p["cobid"] & INVALID and can_id == p["cobid"] & 0x7FF
                                             for p in self.rpdo):
            k = next(i for i, p in enumerate(self.rpdo) if not p["cobid"] & INVALID and can_id == p["cobid"] & 0x7FF)
            self.on_rpdo(k, data)
        elif self.consumer & 0xFFFF and can_id == 0x700 + ((self.consumer >> 16) & 0xFF) and len(data) == 1:
            self.master_seen = self.clock.now
            if self.master_lost:
                self.master_lost = False
                self.error_register = 0
                self.emcy(0x0000)
                self.rec["master_back"] += 1

    def on_nmt(self, cmd):
        self.rec["nmt"].append({"cmd": NMT_NAMES.get(cmd, hex(cmd)), "sync": self.clock.syncs})
        before = self.nmt
        if cmd == 0x01 and self.nmt in (PREOP, STOPPED):
            self.nmt = OPERATIONAL
            for p in self.tpdo:
                p["last"], p["syncs"] = None, 0   # event-driven ones go out at once
        elif cmd == 0x02:
            self.nmt = STOPPED
        elif cmd == 0x80:
            self.nmt = PREOP
        elif cmd == 0x81:
            self.reset_application()
            self.reset_communication()
        elif cmd == 0x82:
            self.reset_communication()
        if before == OPERATIONAL and self.nmt != OPERATIONAL:
            self.set_outputs([0] * self.n_out, "nmt")
        if self.nmt != OPERATIONAL:
            for p in self.rpdo:
                p["pending"] = None

    def on_sdo(self, data):
        if self.nmt == STOPPED:
            return
        if len(data) != 8:
            self.violation(f"SDO request of {len(data)} bytes (CiA 301: 8)")
            return
        cmd, ccs = data[0], data[0] >> 5
        index, sub, mux = data[1] | (data[2] << 8), data[3], data[1:4]
        reply = 0x580 + self.node
        if ccs == 4:                     # the client aborts
            self.upload = None
            return
        if ccs != 3:
            self.upload = None
        try:
            if ccs == 3:
                if self.upload is None:
                    raise Abort(0x05040001, "upload segment request without an upload")
                toggle = (cmd >> 4) & 1
                if toggle != self.upload["toggle"]:
                    self.upload = None
                    raise Abort(0x05030000, "toggle bit not alternated")
                chunk = self.upload["data"][self.upload["offset"]:self.upload["offset"] + 7]
                self.upload["offset"] += len(chunk)
                last = self.upload["offset"] >= len(self.upload["data"])
                self.send(reply, bytes([(toggle << 4) | ((7 - len(chunk)) << 1) | int(last)]) + chunk.ljust(7, b"\0"))
                self.upload = None if last else {**self.upload, "toggle": toggle ^ 1}
            elif ccs == 2 and index == 0x1008:
                if sub != 0:
                    raise Abort(0x06090011, "no sub-index")
                self.upload = {"data": DEVICE_NAME, "offset": 0, "toggle": 0}
                self.send(reply, bytes([0x41]) + mux + le(len(DEVICE_NAME), 4))
            elif ccs == 2:
                value, size = self.read(index, sub)
                self.send(reply, bytes([0x43 | ((4 - size) << 2)]) + mux + le(value, size) + bytes(4 - size))
            elif ccs == 1:
                if not cmd & 0x02:
                    raise Abort(0x05040001, "segmented download not supported")
                size = 4 - ((cmd >> 2) & 3) if cmd & 0x01 else None
                value = int.from_bytes(data[4:4 + (size or 4)], "little")
                self.rec["sdo_writes"].append({"index": f"0x{index:04X}", "sub": sub, "value": value,
                                               "nmt": self.nmt})
                self.write(index, sub, value, size)
                self.send(reply, bytes([0x60]) + mux + bytes(4))
            else:
                raise Abort(0x05040001, f"command specifier {ccs} not supported")
        except Abort as a:
            self.violation(f"SDO 0x{index:04X}:{sub} (cmd 0x{cmd:02X}) aborted 0x{a.code:08X}: {a}")
            self.rec["sdo_aborts"].append({"index": f"0x{index:04X}", "sub": sub, "code": f"0x{a.code:08X}"})
            self.send(reply, bytes([0x80]) + mux + le(a.code, 4))

    def on_rpdo(self, k, data):
        p = self.rpdo[k]
        need = sum(p["map"][i] & 0xFF for i in range(p["count"])) // 8
        if len(data) < need:
            self.violation(f"RPDO{k + 1} of {len(data)} bytes, its mapping needs {need}")
            return
        self.rec["rpdos"] += 1
        if p["type"] <= 240:
            p["pending"] = data
        else:
            self.apply_rpdo(p, data)

    def apply_rpdo(self, p, data):
        if self.master_lost:
            self.rec["rpdos_while_master_lost"] += 1
            return
        outs, off = list(self.outputs), 0
        for i in range(p["count"]):
            e = p["map"][i]
            nbytes = (e & 0xFF) // 8
            if e >> 16 == 0x6200:
                outs[((e >> 8) & 0xFF) - 1] = data[off]
            off += nbytes
        self.set_outputs(outs, "rpdo")

    # ---- cyclic
    def on_sync(self):
        if self.nmt == OPERATIONAL:
            for p in self.rpdo:
                if p["pending"] is not None:
                    data, p["pending"] = p["pending"], None
                    self.apply_rpdo(p, data)
            for k, p in enumerate(self.tpdo):
                if p["cobid"] & INVALID or p["type"] > 240:
                    continue
                p["syncs"] += 1
                if p["type"] == 0 or p["syncs"] >= p["type"]:
                    p["syncs"] = 0
                    self.send_tpdo(k, p, self.pack(p))
        self.timers()

    def pack(self, p):
        out = b""
        for i in range(p["count"]):
            e = p["map"][i]
            v, _ = self.read(e >> 16, (e >> 8) & 0xFF)
            out += le(v, (e & 0xFF) // 8)
        return out

    def send_tpdo(self, k, p, data):
        p["last"], p["at"] = data, self.clock.now
        self.send(p["cobid"] & 0x7FF, data)
        self.rec["tpdos"][k] += 1

    def timers(self):
        now = self.clock.now
        if self.hb_ms and now >= self.hb_next - 1e-9:
            self.hb_next += self.hb_ms / 1000.0
            if self.hb_next <= now:
                self.hb_next = now + self.hb_ms / 1000.0
            self.send(0x700 + self.node, bytes([self.nmt]))
        limit = (self.consumer & 0xFFFF) / 1000.0
        if limit and self.master_seen is not None and not self.master_lost and now - self.master_seen > limit + 1e-9:
            self.master_lost = True
            self.error_register = 0x11           # generic + communication
            self.emcy(0x8130)
            self.set_outputs([0] * self.n_out, "master-lost")
            self.rec["master_lost"] += 1
        if self.nmt != OPERATIONAL:
            return
        for k, p in enumerate(self.tpdo):
            if p["cobid"] & INVALID or p["type"] < 254:
                continue
            data = self.pack(p)
            since = now - p["at"] + 1e-9
            if p["last"] is None or (data != p["last"] and since >= p["inhibit"] / 10000.0) or \
                    (p["event"] and since >= p["event"] / 1000.0):
                self.send_tpdo(k, p, data)

    def emcy(self, code):
        if self.nmt == STOPPED:
            return
        self.send(0x80 + self.node, le(code, 2) + bytes([self.error_register]) + bytes(5))
        self.rec["emcy"].append({"code": f"0x{code:04X}", "sync": self.clock.syncs})

    def send(self, can_id, payload):
        if self.silent:
            self.rec["suppressed"] += 1
            return
        self.bus.send(can_id, payload)

    def violation(self, text):
        msg = f"node {self.node} (bus {self.bus.index}): {text}"
        self.violations.append(msg)
        print(f"cia401_peer: violation: {msg}", file=sys.stderr, flush=True)


# --------------------------------------------------------------------------

def parse_module(text, buses):
    parts = text.split(":")
    if not 2 <= len(parts) <= 4 or not all(p.isdigit() for p in parts):
        raise ValueError(f"--module {text}: expected BUS:NODE[:IN[:OUT]]")
    b, n = int(parts[0]), int(parts[1])
    n_in = int(parts[2]) if len(parts) > 2 else 1
    n_out = int(parts[3]) if len(parts) > 3 else 1
    if b >= buses or not 1 <= n <= 127 or not 1 <= n_in <= 8 or not 0 <= n_out <= 8:
        raise ValueError(f"--module {text}: bus < {buses}, node 1..127, inputs 1..8, outputs 0..8")
    return b, n, n_in, n_out


def parse_knob(text):
    kind, _, rest = text.partition("@")
    f = rest.split(":")
    try:
        if kind == "io-input" and len(f) in (3, 4):
            group, _, bit = f[2].partition(".")
            k = {"kind": kind, "at": float(f[0]), "node": int(f[1]), "group": int(group), "bit": int(bit),
                 "level": int(f[3]) if len(f) == 4 else 0}
            if 1 <= k["group"] <= 8 and 0 <= k["bit"] <= 7 and k["level"] in (0, 1) and k["at"] >= 0:
                return k
        if kind == "io-silent" and len(f) == 2:
            k = {"kind": kind, "at": float(f[0]), "node": int(f[1])}
            if k["at"] >= 0:
                return k
    except ValueError:
        pass
    raise ValueError(f"--fault {text}: expected io-input@S:NODE:GROUP.BIT[:LEVEL] or io-silent@S:NODE")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bus", action="append", required=True,
                    help="udp:DIR, socketcan:IFNAME or IFNAME (repeatable: bus 0, 1, ...)")
    ap.add_argument("--module", action="append", required=True, help="BUS:NODE[:IN[:OUT]] (repeatable)")
    ap.add_argument("--fault", action="append", default=[],
                    help="io-input@S:NODE:GROUP.BIT[:LEVEL] or io-silent@S:NODE (repeatable)")
    ap.add_argument("--out", required=True, help="JSON record")
    ap.add_argument("--timeout", type=float, default=120.0, help="[s] wall-clock limit (exit 3)")
    ap.add_argument("--exit-after-idle", type=float, default=0.0,
                    help="[s] exit after this long without a frame once the master was seen (0: never)")
    ap.add_argument("--heartbeat-ms", type=int, default=0, help="power-on 0x1017 (0 = off)")
    ap.add_argument("--sync-period-us", type=int, default=1000, help="the SYNC period while 0x1006 is 0")
    ap.add_argument("--sync-idle", type=float, default=1.1,
                    help="[s] of wall time without SYNC after which the clock follows the wall clock again")
    ap.add_argument("--ready-file", default="", help="touched once every bus is open and the modules booted")
    try:
        a = ap.parse_args()
        specs = [parse_module(m, len(a.bus)) for m in a.module]
        knobs = [parse_knob(k) for k in a.fault]
    except ValueError as e:
        print(f"cia401_peer: {e}", file=sys.stderr)
        return 2
    if len({(b, n) for b, n, _, _ in specs}) != len(specs):
        print("cia401_peer: --module: a node twice on one bus", file=sys.stderr)
        return 2

    def log(text):
        print(f"cia401_peer: {text}", file=sys.stderr, flush=True)

    stop = {"why": None}

    def on_signal(signum, _frame):
        stop["why"] = signal.Signals(signum).name
    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)

    buses = [open_bus(i, spec, log) for i, spec in enumerate(a.bus)]
    clock = Clock(a.sync_period_us * 1e-6, a.sync_idle)
    violations = []
    modules = []
    summary = {"modules": {}, "violations": violations}
    for b, n, n_in, n_out in specs:
        rec = {"bus": b, "inputs": n_in, "outputs_groups": n_out, "bootups": 0, "nmt": [], "sdo_writes": [],
               "sdo_aborts": [], "outputs": [], "tpdos": [0, 0, 0, 0], "rpdos": 0, "rpdos_while_master_lost": 0,
               "emcy": [], "master_lost": 0, "master_back": 0, "suppressed": 0}
        summary["modules"][f"{b}:{n}"] = rec
        modules.append(Module(n, buses[b], n_in, n_out, a, clock, rec, violations))
    for k in knobs:
        if not any(m.node == k["node"] for m in modules):
            print(f"cia401_peer: --fault {k['kind']}@...:{k['node']}: no module is node {k['node']}", file=sys.stderr)
            return 2

    def apply_knobs(at_start):
        t = clock.since_first_sync()
        for k in knobs:
            if k.get("done") or not (k["at"] <= 0 if at_start else (t is not None and t >= k["at"] - 1e-9)):
                continue
            k["done"] = True
            for m in modules:
                if m.node != k["node"]:
                    continue
                if k["kind"] == "io-silent":
                    m.silent = True
                else:
                    bit = 1 << k["bit"]
                    g = k["group"] - 1
                    if g < m.n_in:
                        m.inputs[g] = (m.inputs[g] | bit) if k["level"] else (m.inputs[g] & ~bit)
                log(f"{k['kind']} on node {m.node} at module time {t}")

    apply_knobs(True)
    for m in modules:
        m.power_on()
    if a.ready_file:
        with open(a.ready_file, "w", encoding="utf-8"):
            pass
    log("ready: " + ", ".join(f"node {m.node} on bus {m.bus.index} ({m.n_in} in, {m.n_out} out)" for m in modules))
    start = last_frame = time.monotonic()
    seen_master = False
    exit_code = 0
    nmt_start_seen = set()
    while stop["why"] is None:
        fds = [b.fs for b in buses] + [b.hs for b in buses if b.hs is not None]
        select.select(fds, [], [], 0.001)
        for b in buses:
            b.poll_hello()
            while True:
                fr = b.recv()
                if fr is None:
                    break
                can_id, data = fr
                last_frame = time.monotonic()
                seen_master = True
                clock.wall_step()
                if can_id == 0x000 and len(data) == 2:
                    for m in modules:
                        if m.bus is b and data[1] in (0, m.node):
                            if data[0] == 0x01:
                                nmt_start_seen.add((b.index, m.node))
                            m.on_nmt(data[0])
                elif can_id == 0x080 and len(data) <= 1:
                    mods = [m for m in modules if m.bus is b]
                    period = next((m.sync_period_us for m in mods if m.sync_period_us), 0) * 1e-6
                    clock.sync(period)
                    apply_knobs(False)
                    for m in mods:
                        m.on_sync()
                else:
                    for m in modules:
                        if m.bus is b:
                            m.on_frame(can_id, data)
            b.flush()
        clock.wall_step()
        for m in modules:
            m.timers()
        now = time.monotonic()
        if a.exit_after_idle and seen_master and now - last_frame > a.exit_after_idle:
            stop["why"] = "idle"
        if now - start > a.timeout:
            stop["why"], exit_code = "timeout", 3
    for _ in range(20):
        if not any(b.pending() for b in buses):
            break
        for b in buses:
            b.flush()
        time.sleep(0.005)
    for m in modules:
        rec = summary["modules"][f"{m.bus.index}:{m.node}"]
        rec["final"] = {"nmt": m.nmt, "outputs": m.outputs_hex(), "inputs": [f"0x{v:02X}" for v in m.inputs],
                        "0x1017": m.hb_ms, "0x1016.1": m.consumer,
                        "tpdo1": {"cobid": m.tpdo[0]["cobid"], "type": m.tpdo[0]["type"],
                                  "event_timer": m.tpdo[0]["event"], "map": m.tpdo[0]["map"][:m.tpdo[0]["count"]]},
                        "rpdo1": {"cobid": m.rpdo[0]["cobid"], "type": m.rpdo[0]["type"],
                                  "map": m.rpdo[0]["map"][:m.rpdo[0]["count"]]}}
        if rec["rpdos"] and (m.bus.index, m.node) not in nmt_start_seen:
            violations.append(f"node {m.node}: RPDOs without NMT start")
    summary["syncs"] = clock.syncs
    summary["ok"] = not violations
    tmp = a.out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=1)
    os.replace(tmp, a.out)
    for b in buses:
        b.close()
    log(f"exit ({stop['why']}): SYNCs {clock.syncs}, violations {len(violations)}")
    if exit_code:
        return exit_code
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
