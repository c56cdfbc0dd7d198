#!/usr/bin/env bash
# wpg-learn against the rig firmware in QEMU (docs/firmware.md): a 20-trial run over TCP to the
# emulated LM3S6965's UART completes with exit code 0 and 20 rows, each trial ok with a finite
# reward and a forward travel. wpg-learn has the driver's default deadlines (a 200 ms watchdog),
# which an emulated CPU on an overloaded host can miss: a trial that ends in a recoverable
# timeout or communication fault is then reported, not failed, as long as most trials are ok
# (the Firmware.* tests check the firmware itself, with deadlines made for QEMU). (Two runs do not give the same log: the plate spins down between
# trials for as long as the host takes, in real time, as on a rig.)
# Usage: wpg_learn_firmware.sh PATH/TO/wpg-learn PATH/TO/qemu-system-arm PATH/TO/wpg-fw-sim.elf
set -u
learn="$1"
qemu="$2"
elf="$3"
dir=$(mktemp -d)
[ -n "${WPG_KEEP:-}" ] && echo "kept in $dir"
qemu_pid=""
stop_qemu() {
  if [ -n "$qemu_pid" ]; then
    # $qemu_pid is timeout's: a TERM reaches QEMU through it, a KILL would orphan QEMU.
    kill "$qemu_pid" 2>/dev/null
    wait "$qemu_pid" 2>/dev/null
    qemu_pid=""
  fi
}
trap 'stop_qemu; [ -n "${WPG_KEEP:-}" ] || rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# start_firmware: boots the firmware in QEMU, its UART0 on a free loopback port ($addr).
start_firmware() {
  stop_qemu
  local port
  port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  : >"$dir/console"
  timeout 120 "$qemu" -M lm3s6965evb -display none -monitor none -kernel "$elf" \
    -serial "tcp:127.0.0.1:$port,server=on,wait=off,nodelay=on" -serial "file:$dir/console" \
    >"$dir/qemu.out" 2>&1 &
  qemu_pid=$!
  addr="tcp://127.0.0.1:$port"
  for _ in $(seq 1 200); do
    grep -q "^wpg-fw:" "$dir/console" && return 0
    sleep 0.05
  done
  fail "the firmware did not boot in QEMU: $(cat "$dir/qemu.out")"
  return 1
}

if start_firmware; then
  timeout 90 "$learn" --quiet --trials 20 --seed 7 --period 0.5 --amplitude 0.02 --rig "$addr" \
    --log "$dir/log.csv" >"$dir/learn.out" 2>&1
  code=$?
  [ "$code" -eq 0 ] || fail "exit code $code: $(cat "$dir/learn.out")"
  rows=$(($(wc -l <"$dir/log.csv") - 1))
  [ "$rows" -eq 20 ] || fail "$rows trial rows, not 20"
  bad=$(tail -n +2 "$dir/log.csv" | awk -F, '$14 == "ok" && ($2 == "nan" || $2 == "inf" || !($16 > 0))' | wc -l)
  [ "$bad" -eq 0 ] || fail "$bad ok trials without a finite reward and travel: $(cat "$dir/log.csv")"
  other=$(tail -n +2 "$dir/log.csv" | awk -F, '$14 != "ok" && !($14 == "rig_fault" && ($17 ~ /^timeout:/ || $17 ~ /^communication:/))' | wc -l)
  [ "$other" -eq 0 ] || fail "$other trials neither ok nor a recoverable link fault: $(cat "$dir/log.csv")"
  ok=$(tail -n +2 "$dir/log.csv" | awk -F, '$14 == "ok"' | wc -l)
  [ "$ok" -ge 15 ] || fail "only $ok of 20 trials ok: $(cat "$dir/log.csv")"
  [ "$ok" -eq 20 ] || echo "note: $((20 - ok)) trials ended in a link timeout on this loaded host (load $(cut -d' ' -f1 /proc/loadavg))"
fi
stop_qemu

if [ "$failures" -ne 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "wpg-learn against the firmware in QEMU: all checks passed"
