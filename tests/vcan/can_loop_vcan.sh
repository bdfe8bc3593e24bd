#!/usr/bin/env bash
# The CAN backend on a real kernel CAN stack: inside the tools/vcan-vm guest
# (Debian's PREEMPT_RT kernel, vcan0 + vcan1), stewartd and stewart-drive-sim
# run as two processes on SocketCAN, three drives per bus, with candump -L
# recording both buses; the traces are checked (tools/can-trace-check: the
# NMT/SDO boot sequence, the SYNC period, one RPDO per drive per cycle, no
# foreign identifiers). Then faults are injected from outside the firmware
# with can-utils, and the firmware's reaction is checked:
#   emcy       a foreign EMCY (cansend, node 1's id) while ENGAGED -> drive-fault, safe stop, exit 1
#   cangen     random frames on identifiers no drive uses (cangen) -> ignored: tracks, parks, exit 0
#   engaging-park  the run ends while ENGAGING (the drives still coming up) -> parks from there, exit 0
#   garbage    fully random identifiers and data (cangen -I r) -> no crash: exit 0 or a latched fault (exit 1), log complete
#   heartbeat  a drive's heartbeat stops (stewart-drive-sim knob) -> heartbeat-lost, exit 1
#   heartbeat-rt  the same in real time: the one heartbeat check on the wall clock
#              (lockstep counts heartbeats in SYNCs on both sides)
#   quirky     leg 2 without 0x1016 (drive_watches_master "none"), leg 3 taking 1.5 s to
#              enable, leg 4 without boot-up message (SDO probe) -> runs, exit 0;
#              quirky-refused: the same drives with the default watch -> refused at boot
#   io-peer-estop  stewartd against the independent CiA 401 module peer (cia401_peer.py) carrying
#              the emergency-stop chain: the chain opens while ENGAGED -> emergency-stop, the
#              drives disabled, exit 1; the module's TPDO1 to the first disable on vcan0, in SYNCs
#
#   tests/vcan/can_loop_vcan.sh --build DIR [--out DIR] [--timeout SEC]   host (CTest: vcan.can_loop)
#   tests/vcan/can_loop_vcan.sh --guest --build DIR                       inside the guest
#
# The real-time run is parked at 100 Hz with a relaxed overrun watchdog: TCG
# emulation says nothing about timing (vcan-vm.md); this is a test of correctness.
# Exit: 0 pass, 1 a check failed, 77 skipped (the "SKIP:" line says why).
set -euo pipefail

HERE="$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
VM_TOOL="${VCAN_VM_TOOL:-$ROOT/tools/vcan-vm}"

fail() { echo "vcan.can_loop: FAIL: $*" >&2; exit 1; }

mode=host build="" out="" timeout=900
while (($#)); do
  case "$1" in
    --guest) mode=guest ;;
    --build) build="$2"; shift ;;
    --out) out="$2"; shift ;;
    --timeout) timeout="$2"; shift ;;
    *) echo "usage: $0 [--guest] --build DIR [--out DIR] [--timeout SEC]" >&2; exit 2 ;;
  esac
  shift
done
[[ -n "$build" ]] || { echo "$0: --build DIR (the build tree with bin/stewartd) is required" >&2; exit 2; }
build="$(cd "$build" && pwd)"
BIN="$build/bin"

loop() { # name, then closed_loop.py arguments
  local name="$1"; shift
  echo "=== $name"
  python3 "$ROOT/tests/can_loop/closed_loop.py" --stewartd "$BIN/stewartd" --drive-sim "$BIN/stewart-drive-sim" \
    --platform "$ROOT/firmware/config/platforms/reference.toml" --out "$OUTDIR/$name" \
    --bus socketcan:vcan0 --bus socketcan:vcan1 --sdo-timeout 1.0 --boot-timeout 20 --lockstep-timeout 2.0 "$@"
}

guest() {
  [[ "${VCAN_VM:-}" == 1 && -n "${VCAN_VM_OUT:-}" ]] || fail "--guest runs inside tools/vcan-vm only"
  OUTDIR="$VCAN_VM_OUT"
  uname -a
  local t0=$SECONDS failed=0

  # 1. Real time (the wall clock) on SocketCAN, both buses recorded with
  # candump (large receive buffers: a TCG guest schedules it late), the
  # traces checked: boot sequence, SYNC period, one RPDO per drive per
  # cycle, no foreign ids. The platform stays parked (a silent host link):
  # under TCG on a loaded host the guest stalls for tens to hundreds of
  # milliseconds, which no control loop survives, so this run checks the
  # master's bus behaviour at 100 Hz and the tolerance is wide; tracking is
  # checked by the lockstep runs, here and on the user-space bus.
  loop realtime --speed 1 --rate 100 --duration 8 --parked --relaxed-timing --feedback-timeout 0.5 \
    --heartbeat-ms 100 --heartbeat-timeout-ms 2000 --master-heartbeat-ms 1000 --candump --expect-exit any || failed=1
  for bus in vcan0 vcan1; do
    nodes=$([[ $bus == vcan0 ]] && echo 1,2,3 || echo 4,5,6)
    echo "--- trace $bus (nodes $nodes)"
    python3 "$ROOT/tools/can-trace-check" "$OUTDIR/realtime/trace-$bus.log" --bus "$bus" --nodes "$nodes" \
      --period-ms 10 --period-tolerance 0.3 || failed=1
  done

  # 1b. Lockstep on SocketCAN (the loop waits for the drives' answers): the
  # closed loop as two processes, both buses recorded and checked (all but
  # the SYNC period, which follows the drives here, not the wall clock).
  # The drive profile of the simulated drive (a DCF) is written at boot and
  # read back. The rows that must track follow a motion about neutral (the
  # paper's trajectory needs about 8 s of approach after the 3.75 s of
  # engaging: in 6 s of loop time they never tracked it).
  local neutral=(--trajectory "$ROOT/tests/can_loop/neutral_sine.csv" --must-track)
  if loop lockstep --speed max --duration 6 "${neutral[@]}" --candump --dcf "$ROOT/firmware/config/drives/stewart-drive-sim.dcf"; then
    for bus in vcan0 vcan1; do
      nodes=$([[ $bus == vcan0 ]] && echo 1,2,3 || echo 4,5,6)
      echo "--- trace $bus (nodes $nodes, lockstep)"
      python3 "$ROOT/tools/can-trace-check" "$OUTDIR/lockstep/trace-$bus.log" --bus "$bus" --nodes "$nodes" --no-period || failed=1
    done
  else
    failed=1
  fi

  # 2. Faults from outside the firmware (lockstep: as fast as the guest allows).
  loop emcy --duration 6 --during 0 --expect-exit 1 --expect-fault "drive-fault on leg 1" -- \
    cansend vcan0 081#1023010000000000 || failed=1
  loop cangen --duration 6 "${neutral[@]}" --during 0.2 --expect-exit 0 -- \
    cangen vcan0 -I 123 -L 8 -D r -g 1 -n 1000 || failed=1
  loop garbage --duration 6 --trajectory "$ROOT/tests/can_loop/neutral_sine.csv" --during 0.2 --expect-exit any -- \
    cangen vcan1 -I r -L r -D r -g 1 -n 500 || failed=1
  loop heartbeat --duration 6 --drive-fault heartbeat-stop@4.5:2 --expect-exit 1 --expect-fault heartbeat-lost || failed=1
  # A run that ends while the drives are still coming up parks from ENGAGING.
  loop engaging-park --duration 2 --expect-exit 0 || failed=1
  # 2b. The wall-clock heartbeat watch: real time, parked at 100 Hz as in 1.
  # (timeouts as wide: a TCG guest stalls), leg 2's heartbeat stops at 1.5 s.
  loop heartbeat-rt --speed 1 --rate 100 --duration 6 --parked --relaxed-timing --feedback-timeout 0.5 \
    --heartbeat-ms 100 --heartbeat-timeout-ms 2000 --master-heartbeat-ms 1000 --drive-fault heartbeat-stop@1.5:2 \
    --expect-exit 1 --expect-fault heartbeat-lost || failed=1

  # 3. Drives as real ones may be (the same rows as can_loop.quirky_drives).
  local quirks=(--drive-fault no-object@0:2:0x1016 --drive-fault slow-enable@0:3:1.5 --drive-fault no-boot-up@0:4)
  loop quirky --duration 6 "${quirks[@]}" --watch heartbeat,none,heartbeat,heartbeat,heartbeat,heartbeat --enable-timeout 2.0 \
    --max-wait-motion 2.0 "--expect-text=NOTE: leg 4's drive sent no boot-up message" || failed=1
  loop quirky-refused --duration 6 "${quirks[@]}" --expect-exit 1 --refused-at-boot \
    "--expect-text=drive_watches_master = \"none\" runs it without" || failed=1

  # 4. stewartd against the independent CiA 401 module peer (cia401_peer.py,
  # Python's AF_CAN socket, node 20 on vcan0: the emergency-stop chain and a
  # gate), the drives by stewart-drive-sim: booted and watched, engaged, the
  # chain opened while ENGAGED -> emergency-stop, the drives disabled, exit
  # 1; from the module's TPDO1 to the first disable on vcan0 (candump),
  # bounded at 20 ms of loop time (the same row as can_loop.io_peer_master's
  # estop). One lockstep run, ~50 s under TCG.
  echo "=== io-peer-estop"
  python3 "$ROOT/tests/can_loop/io_peer_master_test.py" --stewartd "$BIN/stewartd" --drive-sim "$BIN/stewart-drive-sim" \
    --python python3 --platform "$ROOT/firmware/config/platforms/reference.toml" \
    --trajectory "$ROOT/tests/can_loop/neutral_sine.csv" --out "$OUTDIR/io-peer" \
    --bus socketcan:vcan0 --bus socketcan:vcan1 --rows estop \
    --sdo-timeout 1.0 --boot-timeout 20 --lockstep-timeout 2.0 --timeout-scale 10 || failed=1

  echo "guest checks done in $((SECONDS - t0)) s"
  exit "$failed"
}

if [[ "$mode" == guest ]]; then guest; fi

[[ -x "$BIN/stewartd" && -x "$BIN/stewart-drive-sim" ]] || fail "no stewartd / stewart-drive-sim in $BIN"
args=(--timeout "$timeout")
[[ -n "$out" ]] && { rm -rf "$out"; mkdir -p "$out"; args+=(--out "$out"); }
set +e
"$VM_TOOL" "${args[@]}" -- "$HERE/can_loop_vcan.sh" --guest --build "$build"
rc=$?
set -e
exit "$rc"
