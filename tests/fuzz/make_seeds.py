#!/usr/bin/env python3
"""Writes the binary seed corpora of tests/fuzz (canopen, cia402) and copies
the text seeds (config, trajectory_csv) from the shipped files. Re-run after
an input format changes: python3 tests/fuzz/make_seeds.py (from anywhere).
The formats are documented at the top of each fuzz_*.cpp."""
import os
import shutil
import struct
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
CORPUS = os.path.join(HERE, "corpus")


def write(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# ---------------------------------------------------------------- canopen
def frame(cob_id, payload, flags=0):
    data = bytes(payload) + bytes(8 - len(payload))
    return struct.pack("<IBB", cob_id, len(payload), flags) + data


def pdo_map(entries, signed_mask=0):
    """entries: (index, sub, bits)"""
    out = bytes([len(entries), signed_mask])
    for index, sub, bits in entries:
        out += struct.pack("<I", (index << 16) | (sub << 8) | bits)
    return out


NO_MAP = pdo_map([])
node = 1
write("canopen", "nmt_start_all", NO_MAP + frame(0x000, [0x01, 0x00]))
write("canopen", "nmt_reset_comm_node5", NO_MAP + frame(0x000, [0x82, 0x05]))
write("canopen", "sync", NO_MAP + frame(0x080, []) + frame(0x080, [0x01]))
write("canopen", "heartbeat_bootup_operational",
      NO_MAP + frame(0x701, [0x00]) + frame(0x701, [0x05]) + frame(0x77F, [0x7F]))
write("canopen", "emcy_overcurrent", NO_MAP + frame(0x081, [0x10, 0x23, 0x02, 0, 0, 0, 0, 0]))
write("canopen", "emcy_heartbeat_lost", NO_MAP + frame(0x086, [0x30, 0x81, 0x10, 1, 2, 3, 4, 5]))
# SDO: download 0x6060:00 = 10 (CST, 1 byte), its reply, upload 0x6041, reply 2 bytes, abort.
write("canopen", "sdo_download_mode_cst", NO_MAP + frame(0x601, [0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0]))
write("canopen", "sdo_download_reply", NO_MAP + frame(0x581, [0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0]))
write("canopen", "sdo_upload_statusword", NO_MAP + frame(0x601, [0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0]))
write("canopen", "sdo_upload_reply_u16", NO_MAP + frame(0x581, [0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0]))
write("canopen", "sdo_upload_reply_u32", NO_MAP + frame(0x581, [0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00]))
write("canopen", "sdo_abort_no_object", NO_MAP + frame(0x581, [0x80, 0x00, 0x20, 0x00, 0x00, 0x00, 0x02, 0x06]))
write("canopen", "sdo_segmented_unsupported", NO_MAP + frame(0x581, [0x41, 0x08, 0x10, 0x00, 0x10, 0, 0, 0]))
# The motion base's PDOs: RPDO1 controlword (u16) + target torque (i16),
# TPDO1 statusword (u16) + position actual (i32), TPDO2 velocity (i32) + torque (i16).
write("canopen", "rpdo1_controlword_torque",
      pdo_map([(0x6040, 0, 16), (0x6071, 0, 16)], 0b10) + frame(0x201, [0x0F, 0x00, 0x18, 0xFC]))
write("canopen", "tpdo1_statusword_position",
      pdo_map([(0x6041, 0, 16), (0x6064, 0, 32)], 0b10) + frame(0x181, [0x37, 0x02, 0x18, 0xFC, 0xFF, 0xFF]))
write("canopen", "tpdo2_velocity_torque",
      pdo_map([(0x606C, 0, 32), (0x6077, 0, 16)], 0b11) + frame(0x281, [0x00, 0x10, 0x00, 0x00, 0x9C, 0xFF]))
write("canopen", "eight_bytes_map",
      pdo_map([(0x2000, 1, 8)] * 8, 0xAA) + frame(0x381, [1, 2, 3, 4, 5, 6, 7, 0x80]))
write("canopen", "mixed_cycle",
      pdo_map([(0x6041, 0, 16), (0x6064, 0, 32)], 0b10)
      + frame(0x080, [])
      + b"".join(frame(0x180 + n, [0x37, 0x02, n, 0, 0, 0]) for n in range(1, 7))
      + frame(0x701, [0x05]) + frame(0x082, [0x00, 0x00, 0x00, 0, 0, 0, 0, 0]))


# ---------------------------------------------------------------- cia402
def step(op, word=0):
    return struct.pack("<BH", op, word)


MASTER_ENABLED = 3 | (1 << 2)
MASTER_DISABLED = 3
MASTER_QUICKSTOP = 3 | (2 << 2)
RESET = 0x10
write("cia402", "power_up_enable", step(1) + step(MASTER_ENABLED) * 5)
write("cia402", "enable_fault_reset_enable",
      step(1) + step(MASTER_ENABLED) * 4 + step(2) + step(1) + step(MASTER_ENABLED | RESET) + step(MASTER_ENABLED) * 5)
write("cia402", "quick_stop_then_disable",
      step(1) + step(MASTER_ENABLED) * 4 + step(MASTER_QUICKSTOP) * 2 + step(MASTER_DISABLED) * 2)
write("cia402", "raw_controlwords",
      step(1) + step(0, 0x0006) + step(0, 0x0007) + step(0, 0x000F) + step(0, 0x0002) + step(0, 0x000F)
      + step(0, 0x0000) + step(2) + step(1) + step(0, 0x0080) + step(0, 0x0000) + step(0, 0x0080))
write("cia402", "statuswords",
      b"".join(step(1, sw) for sw in (0x0000, 0x0250, 0x0231, 0x0233, 0x1237, 0x0217, 0x021F, 0x0208, 0xFFFF)))

# ---------------------------------------------------------------- host_packet
def host_packet(flags, command, pose=None, velocity=None):
    out = struct.pack("<IBBHIIQq", 0x48575453, 1, flags, command, 0x1234ABCD, 0, 7, 1_000_000_000)
    for v in (pose, velocity):
        if v is not None:
            out += struct.pack("<6d", *v)
    return out + bytes(32)


write("host_packet", "command_engage", host_packet(0x00, 1))
write("host_packet", "setpoint_pose", host_packet(0x01, 0, [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]))
write("host_packet", "setpoint_pose_velocity",
      host_packet(0x03, 0, [0.05, 0.0, 2.02, 0.01, 0.0, 0.0], [0.1, 0.0, 0.0, 0.0, 0.0, 0.0]))
# The Moog 6DOF2000E datagrams (firmware/host moog.hpp): NEW_POSITION (130)
# with roll 0.1, heave -0.2 m; a status datagram (engaged, DOF mode).
write("host_packet", "moog_new_position",
      struct.pack(">I6fI", 130, 0.1, 0.0, -0.2, 0.0, 0.0, 0.0, 0))
write("host_packet", "moog_status", struct.pack(">III6fI", 0, 0, 0x23, 0.1, 0.0, -0.2, 0.0, 0.0, 0.0, 0))
# A status packet (telemetry version 2, docs/host-protocol.md): ENGAGED, one
# refused engage (drives-not-ready, leg 2), zero tag.
write("host_packet", "telemetry_v2",
      struct.pack("<IBBBbQqIBBH", 0x54575453, 2, 3, 0, -1, 42, 5_000_000_000, 1, 0x04, 16, 0)
      + struct.pack("<36d", *([0.0] * 12 + [2.0] * 6 + [0.0] * 18)) + struct.pack("<d", 0.0005)
      + struct.pack("<3Q", 600, 2, 0) + struct.pack("<16Q", *([0] * 16))
      + struct.pack("<ddIBBbBII", 3.2, 41.0, 1, 4, 1, 2, 0, (3 << 16) | 0x11, 0) + bytes(32))

# ---------------------------------------------------------------- text seeds
def git_show(path):
    """The committed version of a shipped file (the working tree may be mid-edit)."""
    try:
        return subprocess.run(["git", "-C", ROOT, "show", "HEAD:" + path], check=True,
                              capture_output=True).stdout
    except subprocess.CalledProcessError:
        with open(os.path.join(ROOT, path), "rb") as f:
            return f.read()


write("config", "stewartd.toml", git_show("firmware/config/stewartd.toml"))
write("config", "reference.toml", git_show("firmware/config/platforms/reference.toml"))
write("config", "many_errors.toml", git_show("tests/config/data/many_errors.toml"))
write("config", "minimal_platform_file.toml", b'platform_file = "platforms/reference.toml"\n')
write("config", "sim_and_log.toml",
      b'platform_file = "platforms/reference.toml"\n[sim]\nrate_hz = 10000\n[sim.sensor]\nlatency_cycles = 1\n'
      b'position_noise = 1e-6\n[log]\npath = "out/x.csv"\nring_capacity = 1024\nevery = 10\n')
write("config", "inline_platform_explicit_joints.toml",
      b"[platform]\nname = \"box\"\n[platform.geometry]\n"
      b"base_joints = [[1,0,0],[0.5,0.866,0],[-0.5,0.866,0],[-1,0,0],[-0.5,-0.866,0],[0.5,-0.866,0]]\n"
      b"top_joints = [[0.5,0.1,0],[0.2,0.5,0],[-0.2,0.5,0],[-0.5,0.1,0],[-0.3,-0.5,0],[0.3,-0.5,0]]\n")

write("trajectory_csv", "heave_pitch.csv", git_show("firmware/trajectory/examples/heave_pitch.csv"))
write("trajectory_csv", "paper_rows.csv",
      b"# a few rows of the paper's trajectory\nt,X,Y,Z,alpha,beta,gamma\n"
      b"0,0,0,2,0,0,0\n0.5,0.05,0,2.02,0.01,0,0\n1,0.1,0.02,2.05,0.02,0.01,0\r\n"
      b"1.5,0.1,0.05,2.05,0,0.02,0.01\n\n2,0,0,2,0,0,0\n")
for name in sorted(os.listdir(os.path.join(ROOT, "tests", "trajectory", "fixtures"))):
    if name.endswith(".csv"):
        write("trajectory_csv", "fixture_" + name, git_show("tests/trajectory/fixtures/" + name))
print("seeds written to", CORPUS)
