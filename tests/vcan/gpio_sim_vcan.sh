#!/usr/bin/env bash
# The GPIO lines' row of the vcan guest (tools/vcan-vm): GpioLines
# (drivers/gpio) on a real, simulated GPIO chip (the kernel's gpio-sim, made
# through configfs), which these machines' own kernels do not offer.
#
# First, without booting anything: does the guest kernel have gpio-sim? The
# answer comes from that kernel's own config (its Debian package's
# /boot/config-*, which tools/vcan-vm caches: `tools/vcan-vm --kernel-config`).
# CONFIG_GPIO_SIM neither y nor m: a "SKIP:" line naming the kernel and the
# option, exit 77. Otherwise the guest boots (with --module gpio-sim when it
# is a module), mounts configfs and runs the GpioLines tests, whose gpio-sim
# test then makes its chip and reads and drives its lines (a skip of that
# test in the guest fails the row).
#
#   tests/vcan/gpio_sim_vcan.sh --test BIN [--out DIR] [--timeout SEC]   on the host (CTest: vcan.gpio_sim)
#   tests/vcan/gpio_sim_vcan.sh --guest BIN                               inside the guest (called by the above)
#
# Exit: 0 pass, 1 a check failed, 77 skipped (the reason on the "SKIP:"
# line), 124/125 the harness timed out / failed.
set -euo pipefail

HERE="$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")" && pwd)"
VM_TOOL="${VCAN_VM_TOOL:-$HERE/../../tools/vcan-vm}"
ME="vcan.gpio_sim"

fail() { echo "$ME: FAIL: $*" >&2; exit 1; }

guest() { # $1 the test binary
  [[ "${VCAN_VM:-}" == 1 ]] || fail "--guest runs inside tools/vcan-vm only"
  uname -r
  if [[ ! -d /sys/kernel/config/gpio-sim ]]; then
    mountpoint -q /sys/kernel/config || mount -t configfs none /sys/kernel/config || fail "cannot mount configfs"
  fi
  [[ -d /sys/kernel/config/gpio-sim ]] || fail "no /sys/kernel/config/gpio-sim in the guest although its kernel has gpio-sim"
  local log="$VCAN_VM_OUT/gpio_lines_test.txt"
  "$1" --gtest_filter='GpioLines.*' 2>&1 | tee "$log"
  local rc=${PIPESTATUS[0]}
  ((rc == 0)) || fail "the GpioLines tests failed in the guest (exit $rc)"
  grep -q '^\[       OK \] GpioLines.GpioSimLinesAreReadAndDriven' "$log" ||
    fail "GpioLines.GpioSimLinesAreReadAndDriven did not run and pass in the guest (see $log)"
}

test_bin="" out="" timeout=540 mode=host
while (($#)); do
  case "$1" in
    --test) test_bin="$2"; shift ;;
    --out) out="$2"; shift ;;
    --timeout) timeout="$2"; shift ;;
    --guest) mode=guest; test_bin="$2"; shift ;;
    *) echo "$ME: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
[[ -n "$test_bin" ]] || { echo "$ME: --test BIN is required" >&2; exit 2; }
if [[ "$mode" == guest ]]; then guest "$test_bin"; exit 0; fi

# The skip decision: the guest kernel's config, read on the host (no boot).
rc=0
info="$("$VM_TOOL" --kernel-config)" || rc=$?
((rc == 0)) || exit "$rc"  # 77: the harness's own SKIP line said why
config="$(sed -n 1p <<<"$info")"
read -r kpkg kver krelease <<<"$(sed -n 2p <<<"$info")"
[[ -f "$config" ]] || fail "tools/vcan-vm --kernel-config named $config, which is not a file"
setting="$(grep -E '^(# )?CONFIG_GPIO_SIM[= ]' "$config" || true)"
case "$setting" in
  CONFIG_GPIO_SIM=y) module=() ;;
  CONFIG_GPIO_SIM=m) module=(--module gpio-sim) ;;
  *)
    echo "SKIP: the guest kernel $krelease ($kpkg $kver) is built without gpio-sim: its config ($config) says" \
         "'${setting:-nothing of CONFIG_GPIO_SIM}', and the GPIO lines' guest row needs CONFIG_GPIO_SIM=y or m" >&2
    exit 77 ;;
esac
[[ -n "$out" ]] || out="$(mktemp -d "${TMPDIR:-/tmp}/gpio-sim-vcan.XXXXXX")"
exec "$VM_TOOL" --out "$out" --timeout "$timeout" "${module[@]}" -- "$HERE/gpio_sim_vcan.sh" --guest "$test_bin"
