#!/usr/bin/env bash
# End-to-end checks of `wpg-learn --rig tcp://...` against wpg-rig-sim:
#  - over TCP the trial log is byte-identical to the in-process mock plate's for the same seed;
#  - a hardware fault stops the run with exit code 3 and a message that says to --resume, the log
#    ends with the fault row and agrees with the uninterrupted run before it, and --resume on a
#    healthy rig completes the run without touching the rows already written;
#  - a rig that stops answering ends the run with exit code 3 and a timeout message;
#  - a rig that is not there is exit code 1, a message naming the address and a hint to try
#    wpg-rig-sim there, and no files;
#  - with 5 % of the frames dropped, or corrupted, a 400-trial run completes with the loss-free
#    run's log;
#  - wpg-rig-sim tells a second client "busy", drops an idle one after --idle-timeout-ms, obeys
#    SIGTERM within a second during a 20 s --delay-ms, and warns when it listens on 0.0.0.0.
# Usage: wpg_learn_rig.sh PATH/TO/wpg-learn PATH/TO/wpg-rig-sim
set -u
learn="$1"
sim="$2"
dir=$(mktemp -d)
sim_pid=""
loss_pids=()
stop_sim() {
  if [ -n "$sim_pid" ]; then
    kill "$sim_pid" 2>/dev/null
    wait "$sim_pid" 2>/dev/null
    sim_pid=""
  fi
}
trap 'stop_sim; for p in "${loss_pids[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done; rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# start_sim ARGS...: starts wpg-rig-sim on a free loopback port and sets $addr to its address.
start_sim() {
  stop_sim
  : >"$dir/sim.out"
  "$sim" --listen tcp://127.0.0.1:0 --seed "${sim_seed:-7}" "$@" >"$dir/sim.out" 2>"$dir/sim.err" &
  sim_pid=$!
  addr=""
  for _ in $(seq 1 200); do
    addr=$(sed -n 's/^wpg-rig-sim: serving on //p' "$dir/sim.out")
    [ -n "$addr" ] && return 0
    sleep 0.05
  done
  fail "wpg-rig-sim did not start: $(cat "$dir/sim.err")"
  return 1
}

# run_learn NAME ARGS...: runs wpg-learn (20 trials, seed 7) with its log in $dir/NAME.csv,
# stderr and stdout in $dir/NAME.out, and sets $code to its exit code.
run_learn() {
  local name="$1"
  shift
  timeout 60 "$learn" --quiet --trials 20 --seed 7 --log "$dir/$name.csv" "$@" \
    >"$dir/$name.out" 2>&1
  code=$?
}
rows() { echo $(($(wc -l <"$1") - 1)); }
status_column() { cut -d, -f14 "$1" | tail -n +2; }

run_learn mock
[ "$code" -eq 0 ] || fail "the mock run exited with $code: $(cat "$dir/mock.out")"

# 1. Same seed, same log, whether the plate is in-process or behind the protocol.
start_sim && {
  run_learn tcp --rig "$addr"
  [ "$code" -eq 0 ] || fail "the TCP run exited with $code: $(cat "$dir/tcp.out")"
  cmp -s "$dir/mock.csv" "$dir/tcp.csv" || fail "the TCP log differs from the mock plate's"
}

# 1b. The default 400-trial run over TCP (rig seed 1, learner wpg::learner_seed(1)) writes, byte
# for byte, the default mock run's reference log of wpg_learn.sh.
sim_seed=1 start_sim && {
  timeout 120 "$learn" --quiet --rig "$addr" --log "$dir/default.csv" >"$dir/default.out" 2>&1 ||
    fail "the default TCP run failed: $(cat "$dir/default.out")"
  sha=$(sha256sum "$dir/default.csv" | cut -d' ' -f1)
  [ "$sha" = 738ef8653e055f23e4f54f6e6502ea8a7c67a822bf94247df3a8854da4ae8b38 ] ||
    fail "the default TCP log changed: SHA-256 $sha"
}

# 2. A hardware fault part-way, then resume on a healthy rig.
start_sim --fault-after 300 && {
  run_learn fault --rig "$addr"
  [ "$code" -eq 3 ] || fail "a hardware fault exited with $code, expected 3"
  grep -qF "rig fault (hardware" "$dir/fault.out" || fail "no hardware fault message: $(cat "$dir/fault.out")"
  grep -qF -- "--resume" "$dir/fault.out" || fail "the fault message does not say to --resume"
  [ -f "$dir/fault.csv.ckpt" ] || fail "no checkpoint after the fault"
  done_rows=$(rows "$dir/fault.csv")
  [ "$done_rows" -ge 2 ] && [ "$done_rows" -lt 20 ] || fail "the fault came after $done_rows trials"
  [ "$(status_column "$dir/fault.csv" | tail -n 1)" = "rig_fault" ] ||
    fail "the last row is not the rig fault"
  head -n "$done_rows" "$dir/fault.csv" | cmp -s - <(head -n "$done_rows" "$dir/mock.csv") ||
    fail "the rows before the fault differ from the uninterrupted run"
  cp "$dir/fault.csv" "$dir/before_resume.csv"
  start_sim && {
    run_learn fault --rig "$addr" --resume
    [ "$code" -eq 0 ] || fail "the resumed run exited with $code: $(cat "$dir/fault.out")"
    [ "$(rows "$dir/fault.csv")" -eq 20 ] || fail "the resumed log has $(rows "$dir/fault.csv") rows"
    [ "$(cut -d, -f1 "$dir/fault.csv" | tail -n +2 | tr '\n' ' ')" = "$(seq -s ' ' 1 20) " ] ||
      fail "the resumed log's trial numbers are not 1 to 20"
    head -n "$((done_rows + 1))" "$dir/fault.csv" | cmp -s - "$dir/before_resume.csv" ||
      fail "the resume changed rows written before the fault"
  }
}

# 3. A rig that stops answering: a typed timeout, not a hang.
start_sim --stall-after 300 && {
  run_learn stall --rig "$addr"
  [ "$code" -eq 3 ] || fail "a stalled rig exited with $code, expected 3"
  grep -qF "timeout" "$dir/stall.out" || fail "no timeout message: $(cat "$dir/stall.out")"
  [ "$(status_column "$dir/stall.csv" | tail -n 1)" = "rig_fault" ] ||
    fail "the stalled run's last row is not a rig fault"
}
stop_sim

# 4. Nobody listening: exit 1, the address and the wpg-rig-sim hint in the message, nothing written.
run_learn absent --rig tcp://127.0.0.1:1
[ "$code" -eq 1 ] || fail "an absent rig exited with $code, expected 1"
grep -qF "tcp://127.0.0.1:1" "$dir/absent.out" || fail "the message does not name the address"
grep -qF "wpg-rig-sim --listen tcp://127.0.0.1:1" "$dir/absent.out" ||
  fail "the message does not say that wpg-rig-sim stands in for a rig: $(cat "$dir/absent.out")"
[ ! -e "$dir/absent.csv" ] || fail "an absent rig left a log behind"
run_learn absent_serial --rig "serial:$dir/no-such-tty"
[ "$code" -eq 1 ] || fail "an absent serial rig exited with $code, expected 1"
grep -qF "wpg-rig-sim --listen pty" "$dir/absent_serial.out" ||
  fail "the serial message does not suggest wpg-rig-sim --listen pty: $(cat "$dir/absent_serial.out")"

# 5. Loss: with 5 % of the frames dropped (either way), or with one bit flipped in 5 % of them, a
# 400-trial run completes, and its log is the loss-free run's byte for byte: a lost ack, Start,
# batch or status costs a retry, never a trial. At 0.5 s periods, 231 of the 400 trials reach the
# rig (the envelope refuses the others before it); each loss waits out a 100 ms reply timeout,
# so the two runs, side by side, take about 25 s of wall time and little CPU.
# loss_sim NAME ARGS...: starts a wpg-rig-sim (seed 1) with ARGS beside any other, sets $addr.
loss_sim() {
  local name="$1"
  shift
  "$sim" --listen tcp://127.0.0.1:0 --seed 1 "$@" >"$dir/$name.sim.out" 2>"$dir/$name.sim.err" &
  loss_pids+=($!)
  addr=""
  for _ in $(seq 1 200); do
    addr=$(sed -n 's/^wpg-rig-sim: serving on //p' "$dir/$name.sim.out")
    [ -n "$addr" ] && return 0
    sleep 0.05
  done
  fail "wpg-rig-sim $* did not start: $(cat "$dir/$name.sim.err")"
  return 1
}
# learn_400 NAME ADDRESS: the 400-trial run (learner seed 1) at 0.5 s periods; its exit code in
# $dir/NAME.code.
learn_400() {
  timeout 200 "$learn" --quiet --period 0.5 --rig "$2" --log "$dir/$1.csv" >"$dir/$1.out" 2>&1
  echo $? >"$dir/$1.code"
}
if loss_sim lossless; then
  learn_400 lossless "$addr"
  loss_sim drop --drop-rate 0.05 && drop_addr="$addr"
  loss_sim corrupt --corrupt-rate 0.05 && corrupt_addr="$addr"
  learn_400 drop "$drop_addr" &
  drop_pid=$!
  learn_400 corrupt "$corrupt_addr" &
  corrupt_pid=$!
  wait "$drop_pid" "$corrupt_pid"
  [ "$(cat "$dir/lossless.code")" -eq 0 ] || fail "the loss-free run failed: $(cat "$dir/lossless.out")"
  [ "$(status_column "$dir/lossless.csv" | grep -c '^ok$')" -ge 200 ] ||
    fail "the loss-free run has fewer than 200 trials that reached the rig"
  for name in drop corrupt; do
    [ "$(cat "$dir/$name.code")" -eq 0 ] || fail "the $name run exited with $(cat "$dir/$name.code"): $(cat "$dir/$name.out")"
    [ "$(rows "$dir/$name.csv")" -eq 400 ] || fail "the $name run logged $(rows "$dir/$name.csv") trials"
    ! status_column "$dir/$name.csv" | grep -q rig_fault ||
      fail "the $name run lost trials to rig faults: $(grep rig_fault "$dir/$name.csv" | head -n 2)"
    cmp -s "$dir/lossless.csv" "$dir/$name.csv" ||
      fail "the $name run's log differs from the loss-free run's: $(diff "$dir/lossless.csv" "$dir/$name.csv" | head -n 4)"
  done
fi
for p in "${loss_pids[@]}"; do
  kill "$p" 2>/dev/null
  wait "$p" 2>/dev/null
done
loss_pids=()

# 6. wpg-rig-sim against its clients. A client that connects and says nothing: meanwhile another
# is told "busy" at once (exit 1, not a hello timeout), and once --idle-timeout-ms has dropped the
# idle one, the next is served.
start_sim --idle-timeout-ms 400 && {
  exec 3<>"/dev/tcp/127.0.0.1/${addr##*:}"
  run_learn busy --rig "$addr"
  [ "$code" -eq 1 ] || fail "a second client exited with $code, expected 1"
  grep -qF "refused the connection: busy" "$dir/busy.out" ||
    fail "the second client was not told busy: $(cat "$dir/busy.out")"
  ! grep -qF "hint:" "$dir/busy.out" ||
    fail "a rig that answered busy came with the hint for a rig that is not there: $(cat "$dir/busy.out")"
  sleep 0.8
  run_learn after_idle --rig "$addr"
  [ "$code" -eq 0 ] || fail "the client after an idle one exited with $code: $(cat "$dir/after_idle.out")"
  exec 3<&-
}
# SIGTERM during a 20 s --delay-ms, with a client waiting for its hello: obeyed within a second.
start_sim --delay-ms 20000 && {
  run_learn delayed --rig "$addr" &
  learn_pid=$!
  sleep 0.3
  t0=$(date +%s%N)
  kill -TERM "$sim_pid"
  wait "$sim_pid"
  sim_code=$?
  waited_ms=$((($(date +%s%N) - t0) / 1000000))
  sim_pid=""
  [ "$waited_ms" -lt 1000 ] || fail "wpg-rig-sim took $waited_ms ms to obey SIGTERM"
  [ "$sim_code" -eq 0 ] || fail "wpg-rig-sim exited with $sim_code on SIGTERM, expected 0"
  wait "$learn_pid"
}
# Listening on every interface comes with a warning on stderr; on loopback, none.
! grep -qF "warning" "$dir/sim.err" || fail "a loopback wpg-rig-sim warned: $(cat "$dir/sim.err")"
"$sim" --listen tcp://0.0.0.0:0 >"$dir/any.out" 2>"$dir/any.err" &
any_pid=$!
for _ in $(seq 1 200); do
  grep -qF "serving on" "$dir/any.out" && break
  sleep 0.05
done
kill "$any_pid" 2>/dev/null
wait "$any_pid" 2>/dev/null
grep -qF "warning: tcp://0.0.0.0:" "$dir/any.err" && grep -qF "reachable from other machines" "$dir/any.err" ||
  fail "listening on 0.0.0.0 gave no warning: $(cat "$dir/any.err")"

if [ "$failures" -eq 0 ]; then echo "wpg-learn --rig tcp: all checks passed"; fi
exit $((failures > 0))
