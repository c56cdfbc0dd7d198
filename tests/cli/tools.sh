#!/usr/bin/env bash
# What every wpg executable shows a user: `--version` prints "NAME VERSION (COMMIT)"; `--help`
# exits 0 with an "Examples:" section and the exit codes (0 done, 1 runtime error, 2 usage error,
# 3 rig fault), and for wpg-learn, wpg-rig-sim and wpg-snr-curves a default for every option; a
# bad flag or value exits 2 (never CLI11's own codes), a runtime error such as an unwritable
# output 1, and nothing is served or written on a usage error. A value that is NaN, infinite,
# beyond a double (1e400), not whole where a count is due (2.5, -1) or an empty path is refused
# by the option's name in a short message (no 300-digit bounds), never aborts the tool.
# Usage: tools.sh "VERSION (COMMIT)" PATH/TO/TOOL...
set -u
version="$1"
shift
dir=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done; rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
exit_codes="Exit codes: 0 done, 1 runtime error, 2 usage error, 3 rig fault."

# expect CODE TOOL ARGS...: runs TOOL ARGS (at most 60 s) and checks its exit code.
expect() {
  local want="$1" tool="$2"
  shift 2
  timeout 60 "$tool" "$@" >"$dir/out" 2>&1
  local code=$?
  [ "$code" -eq "$want" ] ||
    fail "'$(basename "$tool") $*' exited with $code, expected $want: $(head -c 400 "$dir/out")"
}

# refused OPTION TOOL ARGS...: TOOL ARGS is a usage error (2) whose message names OPTION and
# fits in 300 characters.
refused() {
  local option="$1" tool="$2"
  shift 2
  expect 2 "$tool" "$@"
  grep -qF -- "$option" "$dir/out" || fail "'$(basename "$tool") $*' did not name $option: $(cat "$dir/out")"
  [ "$(wc -c <"$dir/out")" -le 300 ] ||
    fail "'$(basename "$tool") $*' said more than 300 characters: $(head -c 400 "$dir/out")"
}

for tool in "$@"; do
  name=$(basename "$tool")
  out=$("$tool" --version 2>&1)
  code=$?
  [ "$code" -eq 0 ] || fail "'$name --version' exited with $code"
  [ "$out" = "$name $version" ] || fail "'$name --version' printed '$out', expected '$name $version'"

  help=$("$tool" --help 2>&1)
  code=$?
  [ "$code" -eq 0 ] || fail "'$name --help' exited with $code"
  grep -qx "Examples:" <<<"$help" || fail "'$name --help' has no Examples: section"
  grep -qxF "$exit_codes" <<<"$help" || fail "'$name --help' does not list the exit codes"
  grep -qF -- "--version" <<<"$help" || fail "'$name --help' does not list --version"
  # Each example is a command line of this tool.
  others=$(sed -n '/^Examples:$/,/^$/p' <<<"$help" | awk -v name="$name" 'NR > 1 && NF && $1 != name')
  [ -z "$others" ] || fail "'$name --help' has examples that run something else: $others"

  case "$name" in
    wpg-learn | wpg-rig-sim | wpg-snr-curves)
      # An option with a value (a type after its name) shows "=DEFAULT" or says "default:".
      missing=$(awk '/^  --/ {
          spec = $0; sub(/^  /, "", spec); sub(/  .*/, "", spec)
          if (spec ~ / / && spec !~ /=/ && $0 !~ /default:/) print spec
        }' <<<"$help")
      [ -z "$missing" ] || fail "'$name --help' shows no default for: $missing"
      ;;
  esac

  expect 2 "$tool" --no-such-flag
  grep -qF "The following argument was not expected" "$dir/out" ||
    fail "'$name --no-such-flag' did not say why: $(cat "$dir/out")"
done

for tool in "$@"; do
  case "$(basename "$tool")" in
    wpg-learn)
      expect 2 "$tool" --trials 0 --log "$dir/learn/log.csv"
      expect 2 "$tool" --trials many --log "$dir/learn/log.csv"
      expect 2 "$tool" --rig tcp://127.0.0.1 --log "$dir/learn/log.csv"
      for value in nan inf -inf 1e400 -1 0 abc ""; do
        refused --radius "$tool" --radius "$value" --log "$dir/learn/log.csv"
      done
      # --sigma NaN is refused, not taken for the default; with the shell sampler, which has no
      # sigma, --sigma is refused rather than ignored.
      refused --sigma "$tool" --sampler gaussian --sigma nan --log "$dir/learn/log.csv"
      refused --sigma "$tool" --sigma 0.05 --log "$dir/learn/log.csv"
      refused --seed "$tool" --seed -1 --log "$dir/learn/log.csv"  # not 2^64 - 1
      refused --trials "$tool" --trials 2.5 --log "$dir/learn/log.csv"
      grep -qF "whole number" "$dir/out" || fail "'--trials 2.5' did not ask for a whole number"
      refused --periods-per-trial "$tool" --periods-per-trial 99999999999 --log "$dir/learn/log.csv"
      refused --log "$tool" --log ""
      refused --checkpoint "$tool" --checkpoint "" --log "$dir/learn/log.csv"
      refused --plot "$tool" --plot "" --log "$dir/learn/log.csv"
      [ ! -e "$dir/learn" ] || fail "a wpg-learn usage error created the log's directory"
      # Values that only the library refuses, after parsing: still before any directory.
      expect 2 "$tool" --amplitude 1 --log "$dir/lib/log.csv"
      expect 2 "$tool" --period 1e-9 --log "$dir/lib/log.csv"
      [ ! -e "$dir/lib" ] || fail "a value the Learner refused created the log's directory"
      ;;
    wpg-rig-sim)
      for listen in bogus serial:/dev/null tcp://127.0.0.1:99999 tcp://:5555; do
        expect 2 "$tool" --listen "$listen"
        grep -qF -- "--listen" "$dir/out" || fail "'--listen $listen' did not name --listen"
        ! grep -qF "serving on" "$dir/out" || fail "'--listen $listen' served all the same"
      done
      expect 2 "$tool" --drop-rate 2
      expect 2 "$tool" --delay-ms -1
      expect 2 "$tool" --idle-timeout-ms 0
      # Named by the flag, short, and never wrapped or run: NaN, 1e400, a fraction or a sign
      # where a count is due.
      refused --drop-rate "$tool" --listen tcp://127.0.0.1:0 --drop-rate nan
      refused --corrupt-rate "$tool" --listen tcp://127.0.0.1:0 --corrupt-rate 1e400
      refused --seed "$tool" --listen tcp://127.0.0.1:0 --seed -1
      refused --fault-after "$tool" --listen tcp://127.0.0.1:0 --fault-after -1
      refused --delay-ms "$tool" --listen tcp://127.0.0.1:0 --delay-ms 2.5
      # A port that is taken is a runtime error, 1.
      "$tool" --listen tcp://127.0.0.1:0 >"$dir/sim.out" 2>&1 &
      pids+=($!)
      addr=""
      for _ in $(seq 1 200); do
        addr=$(sed -n 's/^wpg-rig-sim: serving on //p' "$dir/sim.out")
        [ -n "$addr" ] && break
        sleep 0.05
      done
      if [ -n "$addr" ]; then
        expect 1 "$tool" --listen "$addr"
      else
        fail "wpg-rig-sim did not start: $(cat "$dir/sim.out")"
      fi
      ;;
    wpg-snr-curves)
      expect 2 "$tool" --dim 1
      expect 2 "$tool" --samplers uniform
      expect 2 "$tool" --hessian 1,2,3
      expect 2 "$tool" --point 1
      expect 2 "$tool" --magnitude-min 2 --magnitude-max 1
      expect 2 "$tool" --steps 1 --samples 1
      refused --magnitude-max "$tool" --magnitude-max inf
      refused --noise-vars "$tool" --noise-vars 0,nan
      refused --point "$tool" --point 1,1e400
      refused --seed "$tool" --seed -1
      refused --samples "$tool" --samples 2.5
      refused --csv "$tool" --csv ""
      expect 1 "$tool" --steps 1 --samples 1000 --csv "$dir/no/such/dir/snr.csv"
      expect 0 "$tool" --steps 1 --samples 1000 --noise-vars 0 --csv "$dir/snr.csv"
      ;;
    wpg-quadratic)
      expect 2 "$tool" --trials 0
      expect 2 "$tool" --sampler uniform
      refused --magnitude "$tool" --magnitude nan  # not SIGABRT
      refused --noise "$tool" --noise inf
      refused --trials "$tool" --trials 2.5
      refused --seed "$tool" --seed -1
      ;;
    wpg-carriage)
      expect 2 "$tool" "$dir/a" "$dir/b"
      refused DIR "$tool" ""
      [ ! -e "$dir/a" ] || fail "a wpg-carriage usage error created its directory"
      ;;
    mock_plate_figures | reward_signals | learning_curves)
      expect 2 "$tool" --out  # a missing value
      refused --out "$tool" --out ""
      : >"$dir/file"
      expect 1 "$tool" --out "$dir/file/figures"  # a directory inside a file: unwritable
      ;;& # learning_curves has more below
    learning_curves)
      refused --seeds "$tool" --seeds 2.5 --out "$dir/lc"
      refused --radius "$tool" --radius nan --out "$dir/lc"
      refused --trials-fig6 "$tool" --trials-fig6 -1 --out "$dir/lc"
      [ ! -e "$dir/lc" ] || fail "a learning_curves usage error created its directory"
      ;;
    stroke_waveforms)
      refused --amplitude "$tool" --amplitude nan --out "$dir/sw"
      refused --example "$tool" --example 1 2 inf 4 5 --out "$dir/sw"
      refused --trials "$tool" --log "$dir/none.csv" --trials 1,-2 --csv "$dir/sw.csv"
      refused --out "$tool" --out ""
      [ ! -e "$dir/sw" ] || fail "a stroke_waveforms usage error created its directory"
      ;;
    mock_plate_optimum)
      expect 2 "$tool" --out
      refused --out "$tool" --out ""
      : >"$dir/file"
      expect 1 "$tool" --out "$dir/file/optimum.csv"
      ;;
  esac
done

if [ "$failures" -eq 0 ]; then echo "tools: all checks passed ($# tools)"; fi
exit $((failures > 0))
