#!/usr/bin/env bash
# End-to-end checks of the wpg-learn executable: bad flags exit with 2 and clobber nothing, and a
# run killed midway (SIGKILL) and resumed ends with the same log and checkpoint, byte for byte, as
# a run that never stopped.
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
expect_usage_error "five numbers" --init 1,2,3 --log "$dir/x.csv"
expect_usage_error "not all zero" --init 0,0,0,0,0 --log "$dir/x.csv"
expect_usage_error "The following argument was not expected" --no-such-flag
expect_usage_error "no checkpoint" --resume --log "$dir/none.csv"
expect_usage_error "expected mock, tcp://HOST:PORT" --rig tcp:/missing-slash --log "$dir/x.csv"
[ ! -e "$dir/x.csv" ] || fail "a rejected invocation created its log"

echo "precious" >"$dir/keep.csv"
expect_usage_error "exists; pass --resume" --log "$dir/keep.csv"
[ "$(cat "$dir/keep.csv")" = "precious" ] || fail "an existing log was clobbered"

# Resume after SIGKILL. Episodic trials make the run long enough to be killed midway.
args=(--quiet --trials 60 --periods-per-trial 3 --settle-periods 2 --seed 7)
"$learn" "${args[@]}" --log "$dir/whole.csv" || fail "the uninterrupted run failed"
"$learn" "${args[@]}" --log "$dir/killed.csv" &
pid=$!
for _ in $(seq 1 400); do  # wait until it is part-way through, then kill it hard
  rows=$(($(wc -l <"$dir/killed.csv" 2>/dev/null || echo 0) - 1))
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

if [ "$failures" -eq 0 ]; then echo "wpg-learn CLI: all checks passed"; fi
exit $((failures > 0))
