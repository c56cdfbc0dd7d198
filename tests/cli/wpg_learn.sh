#!/usr/bin/env bash
# End-to-end checks of the wpg-learn executable: bad flags exit with 2 and clobber nothing;
# outputs are never a directory, a link, a device or each other; a torn checkpoint, a foreign log
# and a second run on one checkpoint are refused; resume
# refuses settings that differ in any digit; a huge --trials runs; a checkpoint's missing
# directory is created; --plot paths with quotes and shell syntax are plotted and run nothing;
# --plot-every redraws during the run and across a resume; and
# a run killed midway (SIGKILL) and resumed ends with the same log and checkpoint, byte for byte,
# as a run that never stopped.
# Usage: wpg_learn.sh PATH/TO/wpg-learn
set -u
learn="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

expect_usage_error() {  # expect_usage_error "what it should say" ARGS...
  local want="$1"
  shift
  local out
  out=$("$learn" --quiet "$@" 2>&1)
  local code=$?
  [ "$code" -eq 2 ] || fail "'$*' exited with $code, expected 2"
  grep -qF -- "$want" <<<"$out" || fail "'$*' did not say '$want'; it said: $out"
}

expect_usage_error "--radius" --radius -1 --log "$dir/x.csv"
expect_usage_error "--sampler" --sampler uniform --log "$dir/x.csv"
expect_usage_error "moving-average:GAMMA" --baseline moving-average:7 --log "$dir/x.csv"
expect_usage_error "expected none or moving-average" --baseline median --log "$dir/x.csv"
expect_usage_error "expected none or moving-average" --baseline moving-average@0.5 --log "$dir/x.csv"
expect_usage_error "moving-average:GAMMA" --baseline moving-average: --log "$dir/x.csv"
expect_usage_error "five numbers" --init 1,2,3 --log "$dir/x.csv"
expect_usage_error "five numbers" --init 1,2,3,4,5, --log "$dir/x.csv"
expect_usage_error "is not a number" --init 1,2,,4,5 --log "$dir/x.csv"
expect_usage_error "not all zero" --init 0,0,0,0,0 --log "$dir/x.csv"
# Only the direction of --init matters, at any finite scale, subnormal numbers included.
for scale in 1e154 1e300 1e-200 1e-320; do
  "$learn" --quiet --trials 2 --init "$scale,$scale,$scale,$scale,$scale" \
    --log "$dir/scale$scale.csv" || fail "--init at the scale $scale was refused"
done
expect_usage_error "The following argument was not expected" --no-such-flag
expect_usage_error "no checkpoint" --resume --log "$dir/none.csv"
expect_usage_error "expected mock, tcp://HOST:PORT" --rig tcp:/missing-slash --log "$dir/x.csv"
expect_usage_error "newline" --plot "$dir/a
b" --log "$dir/x.csv"
expect_usage_error "--plot-every: needs --plot DIR" --plot-every 10 --log "$dir/x.csv"
expect_usage_error "--plot-every" --plot-every -1 --plot "$dir/p" --log "$dir/x.csv"
expect_usage_error "--radius: expected auto" --radius fast --log "$dir/x.csv"
expect_usage_error "--radius-init: only with --radius auto" --radius-init 0.2 --log "$dir/x.csv"
expect_usage_error "--radius-init: must be in" --radius auto --radius-init 0.9 --log "$dir/x.csv"
expect_usage_error "works with --sampler shell" --radius auto --sampler gaussian --log "$dir/x.csv"
expect_usage_error "works with --sampler shell" --normalize-reward --baseline none --log "$dir/x.csv"
expect_usage_error "--truth: only with --rig mock" --truth --rig tcp://127.0.0.1:9 --log "$dir/x.csv"
expect_usage_error "--mock-noise-scale" --mock-noise-scale 6 --log "$dir/x.csv"
expect_usage_error "--eval-every" --eval-every -3 --log "$dir/x.csv"
[ ! -e "$dir/x.csv" ] || fail "a rejected invocation created its log"

echo "precious" >"$dir/keep.csv"
expect_usage_error "exists; pass --resume" --log "$dir/keep.csv"
[ "$(cat "$dir/keep.csv")" = "precious" ] || fail "an existing log was clobbered"

# Outputs are created safely. Each check below failed on f48c527.
# A directory, a link or a FIFO at an output path is refused even with --overwrite, and left as
# it was; nothing else is written.
mkdir -p "$dir/d/sub"
expect_usage_error "is a directory, not a regular file" --trials 2 --log "$dir/d" --overwrite
[ -d "$dir/d/sub" ] && [ ! -e "$dir/d.tmp" ] && [ ! -e "$dir/d.ckpt" ] ||
  fail "--overwrite replaced a directory"
echo "precious" >"$dir/target"
ln -s "$dir/target" "$dir/link.csv"
expect_usage_error "is a symbolic link" --trials 2 --log "$dir/link.csv" --overwrite
mkfifo "$dir/fifo.ckpt"
expect_usage_error "is a FIFO" --trials 2 --log "$dir/f.csv" --checkpoint "$dir/fifo.ckpt"
# Links planted at the temporary names are removed, never followed; --overwrite leaves no
# <log>.tmp behind.
ln -s "$dir/target" "$dir/planted.csv.tmp"
ln -s "$dir/target" "$dir/planted.csv.ckpt.tmp"
"$learn" --quiet --trials 3 --log "$dir/planted.csv" || fail "the run with planted links failed"
"$learn" --quiet --trials 3 --log "$dir/planted.csv" --overwrite || fail "the --overwrite run failed"
[ "$(cat "$dir/target")" = "precious" ] || fail "a link planted at a temporary name was followed"
[ ! -L "$dir/planted.csv" ] && [ ! -L "$dir/planted.csv.ckpt" ] || fail "an output became a link"
[ ! -e "$dir/planted.csv.tmp" ] || fail "--overwrite left the log's temporary file behind"
# No two outputs on one path: refused before anything is written.
expect_usage_error "are the same file" --trials 2 --log "$dir/same.csv" --checkpoint "$dir/same.csv"
expect_usage_error "are the same file" --trials 2 --log "$dir/same.csv" --checkpoint "$dir/same.csv.tmp"
expect_usage_error "are the same file" --trials 2 --log "$dir/pl/plot.gp" --plot "$dir/pl"
[ ! -e "$dir/same.csv" ] && [ ! -e "$dir/same.csv.tmp" ] && [ ! -e "$dir/pl" ] ||
  fail "a refused pair of outputs wrote a file"
# A flag refused once the settings are checked (a stroke beyond the rig's limit) creates no
# output directory.
expect_usage_error "max_abs_z_m" --amplitude 1 --log "$dir/nodir/sub/x.csv"
[ ! -e "$dir/nodir" ] || fail "a refused run created its log's directory"
# An existing --plot DIR's files are not replaced without --overwrite.
mkdir -p "$dir/oldplot"
echo "mine" >"$dir/oldplot/waveforms.csv"
expect_usage_error "waveforms.csv' exists" --trials 2 --log "$dir/op.csv" --plot "$dir/oldplot"
[ "$(cat "$dir/oldplot/waveforms.csv")" = "mine" ] && [ ! -e "$dir/op.csv" ] ||
  fail "--plot replaced an existing waveforms.csv"

# The checkpoint is sealed and tied to its log. Each check below failed on f48c527.
"$learn" --quiet --trials 4 --log "$dir/t.csv" || fail "the 4-trial run failed"
"$learn" --quiet --trials 4 --seed 2 --log "$dir/u.csv" || fail "the seed-2 run failed"
cp "$dir/t.csv.ckpt" "$dir/t.ckpt.whole"
for length in 0 17 100 $(($(wc -c <"$dir/t.ckpt.whole") - 1)); do  # torn at some lengths
  head -c "$length" "$dir/t.ckpt.whole" >"$dir/t.csv.ckpt"
  out=$("$learn" --quiet --trials 6 --log "$dir/t.csv" --resume 2>&1) &&
    fail "a checkpoint torn at $length bytes was resumed"
  grep -qF "torn or edited checkpoint" <<<"$out" || fail "a torn checkpoint: $out"
done
{ cat "$dir/t.ckpt.whole"; echo "garbage"; } >"$dir/t.csv.ckpt"
out=$("$learn" --quiet --trials 6 --log "$dir/t.csv" --resume 2>&1) &&
  fail "a checkpoint with trailing garbage was resumed"
cp "$dir/t.ckpt.whole" "$dir/t.csv.ckpt"
cp "$dir/u.csv" "$dir/t.csv"  # another run's log with as many rows
out=$("$learn" --quiet --trials 6 --log "$dir/t.csv" --resume 2>&1) &&
  fail "a log of another run was resumed"
grep -qF "are not the ones the checkpoint covers" <<<"$out" || fail "a foreign log: $out"
cmp -s "$dir/t.csv" "$dir/u.csv" && cmp -s "$dir/t.csv.ckpt" "$dir/t.ckpt.whole" ||
  fail "a refused resume changed the log or the checkpoint"
# f48c527's checkpoint (format version 2) is refused by name.
if [ -x /work/old/build/release/examples/wpg-learn ]; then
  /work/old/build/release/examples/wpg-learn --quiet --trials 2 --log "$dir/v2.csv" ||
    fail "f48c527's wpg-learn failed"
  out=$("$learn" --quiet --trials 4 --log "$dir/v2.csv" --resume 2>&1) &&
    fail "a version-2 checkpoint was resumed"
  grep -qF "format version 2, but this wpg reads version 3" <<<"$out" || fail "version 2: $out"
fi
# Two runs at once on one checkpoint: the second --resume is refused at once, by name.
"$learn" --quiet --trials 1000000000000 --log "$dir/busy.csv" &
busy=$!
for _ in $(seq 1 500); do [ -s "$dir/busy.csv.ckpt" ] && break; sleep 0.01; done
out=$(timeout 5 "$learn" --quiet --trials 1000000000000 --log "$dir/busy.csv" --resume 2>&1)
code=$?
kill -KILL "$busy" 2>/dev/null
wait "$busy" 2>/dev/null
[ "$code" -eq 1 ] || fail "a second --resume on a running checkpoint exited with $code, not 1"
grep -qF "is in use by another run" <<<"$out" || fail "a second --resume: $out"
# --durable (the mock's default is off): the same log, byte for byte.
"$learn" --quiet --trials 5 --durable --log "$dir/durable.csv" || fail "the --durable run failed"
"$learn" --quiet --trials 5 --log "$dir/fast.csv" || fail "the 5-trial run failed"
cmp -s "$dir/durable.csv" "$dir/fast.csv" || fail "--durable changed the log"

# Resume refuses different settings, however small the difference (the fingerprint is exact),
# and leaves the log as it was.
"$learn" --quiet --trials 3 --log "$dir/fp.csv" || fail "the fingerprint run failed"
cp "$dir/fp.csv" "$dir/fp.before"
for change in "--radius 0.1000004" "--learning-rate 0.1500001" "--amplitude 0.03000001"; do
  # shellcheck disable=SC2086 # $change is a flag and its value
  out=$("$learn" --quiet --trials 5 --log "$dir/fp.csv" --resume $change 2>&1)
  code=$?
  [ "$code" -ne 0 ] || fail "a resume with $change was accepted"
  grep -qF "configured as" <<<"$out" || fail "a resume with $change did not say why: $out"
done
cmp -s "$dir/fp.csv" "$dir/fp.before" || fail "a refused resume changed the log"

# A huge --trials is a long run, not an allocation failure: it is still running after 2 s.
timeout 2 "$learn" --quiet --trials 1000000000000 --log "$dir/long.csv" >/dev/null 2>&1
code=$?
[ "$code" -eq 124 ] || fail "--trials 1000000000000 exited with $code instead of running"

# A checkpoint in a directory that does not exist yet: the directory is created, and the run
# can be resumed.
"$learn" --quiet --trials 3 --log "$dir/ck.csv" --checkpoint "$dir/new/sub/ck.ckpt" ||
  fail "a run with --checkpoint in a new directory failed"
[ -f "$dir/new/sub/ck.ckpt" ] || fail "the checkpoint in a new directory was not written"
"$learn" --quiet --trials 5 --log "$dir/ck.csv" --checkpoint "$dir/new/sub/ck.ckpt" --resume ||
  fail "resuming from a checkpoint in a new directory failed"
[ $(($(wc -l <"$dir/ck.csv") - 1)) -eq 5 ] || fail "the resumed run did not reach 5 trials"

# --plot and --log paths with a quote, $, $( ) and backquotes: the PNGs appear and nothing runs.
if command -v gnuplot >/dev/null; then
  plotdir="$dir/it's \$HOME \$(touch $dir/injected1) \`touch $dir/injected2\`"
  "$learn" --quiet --trials 20 --log "$plotdir/log's.csv" --plot "$plotdir" ||
    fail "the run with an awkward --plot directory failed"
  for png in learning_curve.png waveforms.png; do
    [ -s "$plotdir/$png" ] || fail "--plot did not write $png into '$plotdir'"
  done
  [ ! -e "$dir/injected1" ] && [ ! -e "$dir/injected2" ] ||
    fail "a command in the --plot path was run"

  # --plot-every 10: gnuplot draws after trials 10 and 20 of a 30-trial run, while the run goes
  # on, and once more at the end; the PNGs of the first drawing are there for the second. A
  # gnuplot in front of the real one records, at each call, the trials in the log and the PNGs
  # in the directory. A resumed run keeps the cadence (trial 40) and draws the whole log.
  mkdir -p "$dir/bin"
  cat >"$dir/bin/gnuplot" <<EOF
#!/bin/sh
echo "\$((\$(wc -l <"$dir/every/log.csv") - 1)) \$(ls "$dir/every" | grep -c 'png\$')" >>"$dir/calls"
exec "$(command -v gnuplot)" "\$@"
EOF
  chmod +x "$dir/bin/gnuplot"
  PATH="$dir/bin:$PATH" "$learn" --quiet --trials 30 --plot-every 10 --plot "$dir/every" \
    --log "$dir/every/log.csv" || fail "the --plot-every run failed"
  "$learn" --quiet --trials 30 --log "$dir/plain.csv" || fail "the 30-trial run failed"
  cmp -s "$dir/every/log.csv" "$dir/plain.csv" || fail "--plot-every changed the log"
  calls=$(paste -sd, "$dir/calls")
  [ "$calls" = "10 0,20 2,30 2" ] ||
    fail "--plot-every 10 of 30 trials: gnuplot saw (trials, PNGs) '$calls', not '10 0,20 2,30 2'"
  PATH="$dir/bin:$PATH" "$learn" --quiet --trials 50 --plot-every 10 --plot "$dir/every" \
    --log "$dir/every/log.csv" --resume || fail "the resumed --plot-every run failed"
  calls=$(paste -sd, "$dir/calls")
  [ "$calls" = "10 0,20 2,30 2,40 2,50 2" ] ||
    fail "--plot-every across a resume: gnuplot saw '$calls', not '... 40 2,50 2'"
  grep -qx "done = 50" "$dir/every/plot.gp" || fail "the last plot.gp does not draw 50 trials"
  for png in learning_curve.png waveforms.png; do
    [ -s "$dir/every/$png" ] || fail "--plot-every did not leave $png"
    [ ! -e "$dir/every/$png.tmp" ] || fail "--plot-every left $png.tmp behind"
  done
else
  echo "note: gnuplot is not installed; the --plot checks are skipped"
fi

# The default run writes the reference log, byte for byte: the SHA-256 of `wpg-learn --log L` (400
# one-flap trials, seed 1) and of an episodic Gaussian run (seed 7), both taken from the wpg-learn
# that gave the learner a stream of its own (plate seeded N, learner wpg::learner_seed(N)); they
# were the same on two runs and in the Release and the dev build. f48c527's wpg-learn, which
# seeded both with N, wrote other logs (SHA-256 cb2b2fc8... and bc3b391f...), so this fails on it.
"$learn" --quiet --log "$dir/default.csv" || fail "the default run failed"
sha=$(sha256sum "$dir/default.csv" | cut -d' ' -f1)
[ "$sha" = 738ef8653e055f23e4f54f6e6502ea8a7c67a822bf94247df3a8854da4ae8b38 ] ||
  fail "the default log changed: SHA-256 $sha"
"$learn" --quiet --seed 7 --trials 60 --periods-per-trial 3 --settling-periods 2 \
  --sampler gaussian --log "$dir/gaussian.csv" || fail "the Gaussian run failed"
sha=$(sha256sum "$dir/gaussian.csv" | cut -d' ' -f1)
[ "$sha" = 188e6932e8d91baf2657410e48d1be1f1470cc88bb268026df616293799cb330 ] ||
  fail "the episodic Gaussian log changed: SHA-256 $sha"

# Resume after SIGKILL. Episodic trials make the run long enough to be killed midway.
args=(--quiet --trials 60 --periods-per-trial 3 --settling-periods 2 --seed 7)
"$learn" "${args[@]}" --log "$dir/whole.csv" || fail "the uninterrupted run failed"
"$learn" "${args[@]}" --log "$dir/killed.csv" &
pid=$!
for _ in $(seq 1 400); do  # wait until it is part-way through, then kill it hard
  rows=$(($(wc -l 2>/dev/null <"$dir/killed.csv" || echo 0) - 1))
  [ "$rows" -ge 10 ] && break
  sleep 0.01
done
kill -KILL "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
rows=$(($(wc -l <"$dir/killed.csv") - 1))
echo "killed after $rows of 60 trials"
[ "$rows" -lt 60 ] || echo "note: the run finished before the kill; resume is then a no-op"
"$learn" "${args[@]}" --log "$dir/killed.csv" --resume || fail "the resumed run failed"
cmp -s "$dir/whole.csv" "$dir/killed.csv" || fail "the resumed log differs from the uninterrupted one"
cmp -s "$dir/whole.csv.ckpt" "$dir/killed.csv.ckpt" ||
  fail "the resumed checkpoint differs from the uninterrupted one"

# Stroke parameterisations, learned period and amplitude, eligibility traces (issue 12).
expect_usage_error "--policy: expected spline, base-waveforms or fourier:K" --policy fourier:0 \
  --log "$dir/x.csv"
expect_usage_error "--policy: expected spline" --policy wavelet --log "$dir/x.csv"
expect_usage_error "3 numbers W1,W2,W3" --policy base-waveforms --init 1,2 --log "$dir/x.csv"
expect_usage_error "--learn-period: expected MIN:MAX" --learn-period 1.6:0.8 --log "$dir/x.csv"
expect_usage_error "--learn-period: expected MIN:MAX" --learn-period 1.6 --log "$dir/x.csv"
expect_usage_error "beyond the rig's limits" --learn-period 0.1:1.6 --log "$dir/x.csv"
expect_usage_error "beyond the rig's limits" --learn-amplitude 0.02:0.06 --log "$dir/x.csv"
expect_usage_error "the initial --period 1 s must lie within 1.2:1.6" --learn-period 1.2:1.6 \
  --log "$dir/x.csv"
expect_usage_error "--trace-decay" --trace-decay 1 --log "$dir/x.csv"
[ ! -e "$dir/x.csv" ] || fail "a rejected invocation created its log"
"$learn" --quiet --trials 30 --log "$dir/nodecay.csv" || fail "the run without --trace-decay failed"
"$learn" --quiet --trials 30 --trace-decay 0 --log "$dir/decay0.csv" || fail "--trace-decay 0 failed"
cmp -s "$dir/nodecay.csv" "$dir/decay0.csv" || fail "--trace-decay 0 changed the log"
cmp -s "$dir/nodecay.csv.ckpt" "$dir/decay0.csv.ckpt" ||
  fail "--trace-decay 0 changed the checkpoint"
"$learn" --quiet --trials 5 --policy fourier:4 --learn-period 0.8:1.6 --learn-amplitude 0.02:0.04 \
  --log "$dir/timed.csv" || fail "a fourier:4 run learning T and A failed"
head -1 "$dir/timed.csv" | grep -q ',z5,z6,period_s,amplitude_m,status,' ||
  fail "the timed log's header lacks period_s,amplitude_m after z1..z6: $(head -1 "$dir/timed.csv")"
"$learn" --quiet --trials 5 --policy base-waveforms --init sine --log "$dir/base.csv" ||
  fail "a base-waveforms run failed"
head -1 "$dir/base.csv" | grep -q '^trial,reward,baseline,w1,w2,w3,z1,z2,z3,status,' ||
  fail "the base-waveforms log's header: $(head -1 "$dir/base.csv")"
# A traced run learning T and A, killed midway and resumed, ends as one that never stopped.
args=(--quiet --trials 40 --periods-per-trial 3 --settling-periods 2 --seed 3 --trace-decay 0.5
  --learn-period 0.8:1.6)
"$learn" "${args[@]}" --log "$dir/twhole.csv" || fail "the uninterrupted traced run failed"
"$learn" "${args[@]}" --log "$dir/tkilled.csv" &
pid=$!
for _ in $(seq 1 400); do
  rows=$(($(wc -l 2>/dev/null <"$dir/tkilled.csv" || echo 0) - 1))
  [ "$rows" -ge 8 ] && break
  sleep 0.01
done
kill -KILL "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
echo "traced run killed after $(($(wc -l <"$dir/tkilled.csv") - 1)) of 40 trials"
"$learn" "${args[@]}" --log "$dir/tkilled.csv" --resume || fail "the resumed traced run failed"
cmp -s "$dir/twhole.csv" "$dir/tkilled.csv" || fail "the resumed traced log differs"
cmp -s "$dir/twhole.csv.ckpt" "$dir/tkilled.csv.ckpt" || fail "the resumed traced checkpoint differs"
# The same with this issue's flags: the truth column, evaluation rows, another noise level and the
# SNR-tuned radius with its estimators in the checkpoint.
args=(--quiet --trials 120 --truth --eval-every 7 --mock-noise-scale 2 --radius auto
  --radius-init 0.05 --seed 4)
"$learn" "${args[@]}" --log "$dir/whole_auto.csv" || fail "the uninterrupted auto run failed"
head -1 "$dir/whole_auto.csv" | grep -q ',detail,true_reward$' || fail "no true_reward column"
[ "$(grep -c ',evaluation,' "$dir/whole_auto.csv")" -eq 17 ] || fail "not 120 / 7 = 17 evaluation rows"
"$learn" "${args[@]}" --log "$dir/killed_auto.csv" &
pid=$!
for _ in $(seq 1 400); do
  rows=$(($(wc -l 2>/dev/null <"$dir/killed_auto.csv" || echo 0) - 1))
  [ "$rows" -ge 30 ] && break
  sleep 0.01
done
kill -KILL "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
echo "auto run killed after $(($(wc -l <"$dir/killed_auto.csv") - 1)) of 137 rows"
"$learn" "${args[@]}" --log "$dir/killed_auto.csv" --resume || fail "the resumed auto run failed"
cmp -s "$dir/whole_auto.csv" "$dir/killed_auto.csv" ||
  fail "the resumed auto log differs from the uninterrupted one"
cmp -s "$dir/whole_auto.csv.ckpt" "$dir/killed_auto.csv.ckpt" ||
  fail "the resumed auto checkpoint differs from the uninterrupted one"
"$learn" --quiet --trials 20 --radius auto --radius-init 0.05 --seed 4 \
  --log "$dir/other_auto.csv" || fail "the auto run without --truth failed"
"$learn" "${args[@]}" --log "$dir/other_auto.csv" --resume 2>/dev/null &&
  fail "a checkpoint without --truth, --eval-every and --mock-noise-scale resumed a run with them"

if [ "$failures" -eq 0 ]; then echo "wpg-learn CLI: all checks passed"; fi
exit $((failures > 0))
