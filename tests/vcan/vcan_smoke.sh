#!/usr/bin/env bash
# Smoke test of the vcan guest (tools/vcan-vm): boots the guest, and inside it
# records vcan0 and vcan1 with `candump -L`, sends a frame with cansend and
# periodic frames through python3-can's socketcan broadcast manager (can-bcm),
# checks loopback UDP, that the kernel is PREEMPT_RT, and the trace; then the
# host checks the same trace again in the out folder (the writable export).
#
#   tests/vcan/vcan_smoke.sh [--out DIR] [--timeout SEC]   on the host (CTest: vcan.smoke)
#   tests/vcan/vcan_smoke.sh --guest                        inside the guest (called by the above)
#
# Exit: 0 pass, 1 a check failed, 77 skipped (the guest cannot run here; the
# "SKIP:" line says why), 124/125 the harness timed out / failed.
set -euo pipefail

HERE="$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")" && pwd)"
VM_TOOL="${VCAN_VM_TOOL:-$HERE/../../tools/vcan-vm}"

fail() { echo "vcan.smoke: FAIL: $*" >&2; exit 1; }

# The checks of the trace, run in the guest and again on the host.
check_trace() { # $1 candump -L log
  local log="$1" n
  [[ -s "$log" ]] || fail "$log is empty or missing"
  grep -Eq '^\([0-9]+\.[0-9]+\) vcan0 123#DEADBEEF$' "$log" || fail "no 'vcan0 123#DEADBEEF' (cansend) in $log"
  grep -Eq '^\([0-9]+\.[0-9]+\) vcan1 701#05$' "$log" || fail "no 'vcan1 701#05' (python3-can send) in $log"
  n=$(grep -Ec ' vcan0 080#$' "$log" || true)
  ((n >= 5)) || fail "only $n periodic 'vcan0 080#' frames (broadcast manager) in $log, want >= 5"
  n=$(grep -Ec ' vcan1 181#0102$' "$log" || true)
  ((n >= 5)) || fail "only $n periodic 'vcan1 181#0102' frames (broadcast manager) in $log, want >= 5"
}

guest() {
  [[ "${VCAN_VM:-}" == 1 && -n "${VCAN_VM_OUT:-}" ]] || fail "--guest runs inside tools/vcan-vm only"
  local out="$VCAN_VM_OUT" t0 b
  t0=$(date +%s.%N)

  uname -a | tee "$out/uname.txt"
  grep -q PREEMPT_RT "$out/uname.txt" || fail "the guest kernel is not PREEMPT_RT"
  for b in vcan0 vcan1; do
    ip -details link show "$b" | grep -q 'vcan' || fail "$b is not a vcan interface"
    ip link show "$b" | grep -q ',UP' || fail "$b is not up"
  done
  ip -o addr show lo | grep -q 'inet 127.0.0.1/' || fail "lo has no 127.0.0.1"

  candump -L vcan0 vcan1 > "$out/candump.log" 2> "$out/candump.err" &
  local dump=$!
  # Ready when its raw sockets are registered on both buses (no frame lost).
  local i
  for ((i = 0; i < 200; i++)); do
    if awk '/^receive list/ { all = index($0, "rx_all") > 0 } all && $1 ~ /^vcan[01]$/ { seen[$1] = 1 }
            END { exit !(seen["vcan0"] && seen["vcan1"]) }' /proc/net/can/rcvlist_all; then break; fi
    sleep 0.1
  done
  ((i < 200)) || fail "candump did not open vcan0 and vcan1 within 20 s: $(cat "$out/candump.err")"

  cansend vcan0 123#DEADBEEF

  python3 - <<'PY'
import socket, time
import can
from can.interfaces.socketcan.socketcan import CyclicSendTask

with can.Bus(interface="socketcan", channel="vcan0") as b0, \
     can.Bus(interface="socketcan", channel="vcan1") as b1, \
     can.Bus(interface="socketcan", channel="vcan1") as r1:
    # Periodic frames through the kernel's broadcast manager (can-bcm).
    sync = b0.send_periodic(can.Message(arbitration_id=0x080, data=b"", is_extended_id=False), 0.01)
    pdo = b1.send_periodic(can.Message(arbitration_id=0x181, data=b"\x01\x02", is_extended_id=False), 0.02)
    assert isinstance(sync, CyclicSendTask) and isinstance(pdo, CyclicSendTask), (type(sync), type(pdo))
    b1.send(can.Message(arbitration_id=0x701, data=b"\x05", is_extended_id=False))
    got, boot, deadline = 0, False, time.monotonic() + 10.0
    while time.monotonic() < deadline and (got < 10 or not boot):
        m = r1.recv(1.0)
        if m is None:
            continue
        got += m.arbitration_id == 0x181 and bytes(m.data) == b"\x01\x02"
        boot |= m.arbitration_id == 0x701 and bytes(m.data) == b"\x05"
    time.sleep(0.2)
    sync.stop()
    pdo.stop()
    assert boot, "0x701 not received on vcan1"
    assert got >= 10, f"only {got} periodic 0x181 frames received on vcan1"
    print(f"python-can {can.__version__}: socketcan vcan0+vcan1, BCM periodic tasks, {got} x 0x181 received")

# Loopback: UDP on 127.0.0.1.
with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as rx, socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as tx:
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(5)
    tx.sendto(b"ping", rx.getsockname())
    assert rx.recv(16) == b"ping"
    print("udp 127.0.0.1 loopback ok")
PY

  sleep 0.2
  kill -INT "$dump"
  wait "$dump" || true
  check_trace "$out/candump.log"
  echo "guest: trace ok ($(wc -l < "$out/candump.log") frames); guest part took $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s"
}

host() {
  local out="" timeout=480
  while (($#)); do
    case "$1" in
      --out) out="$2"; shift ;;
      --timeout) timeout="$2"; shift ;;
      *) echo "vcan_smoke.sh: unknown argument '$1'" >&2; exit 2 ;;
    esac
    shift
  done
  [[ -n "$out" ]] || out="$(mktemp -d "${TMPDIR:-/tmp}/vcan-smoke.XXXXXX")"
  mkdir -p "$out"
  rm -f "$out/candump.log" "$out/uname.txt"
  local rc=0 t0=$SECONDS
  "$VM_TOOL" --out "$out" --timeout "$timeout" -- "$HERE/vcan_smoke.sh" --guest || rc=$?
  ((rc == 0)) || { echo "vcan.smoke: guest run exited $rc (out folder $out)" >&2; exit "$rc"; }
  check_trace "$out/candump.log"
  grep -q PREEMPT_RT "$out/uname.txt" || fail "uname.txt on the host does not say PREEMPT_RT"
  echo "vcan.smoke: PASS in $((SECONDS - t0)) s (trace $out/candump.log)"
}

if [[ "${1:-}" == --guest ]]; then guest; else host "$@"; fi
