#!/usr/bin/env bash
# What every wpg executable shows a user: `--version` prints "NAME VERSION (COMMIT)"; `--help`
# exits 0 with an "Examples:" section and the exit codes (0 done, 1 runtime error, 2 usage error,
# 3 rig fault), and for wpg-learn, wpg-rig-sim and wpg-snr-curves a default for every option; a
# bad flag or value exits 2 (never CLI11's own codes), a runtime error such as an unwritable
# output 1, and nothing is served or written on a usage error.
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
      [ ! -e "$dir/learn" ] || fail "a wpg-learn usage error created the log's directory"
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
      expect 1 "$tool" --steps 1 --samples 1000 --csv "$dir/no/such/dir/snr.csv"
      expect 0 "$tool" --steps 1 --samples 1000 --noise-vars 0 --csv "$dir/snr.csv"
      ;;
    wpg-quadratic)
      expect 2 "$tool" --trials 0
      expect 2 "$tool" --sampler uniform
      ;;
    wpg-carriage)
      expect 2 "$tool" "$dir/a" "$dir/b"
      [ ! -e "$dir/a" ] || fail "a wpg-carriage usage error created its directory"
      ;;
    mock_plate_figures | reward_signals | learning_curves)
      expect 2 "$tool" --out  # a missing value
      : >"$dir/file"
      expect 1 "$tool" --out "$dir/file/figures"  # a directory inside a file: unwritable
      ;;
    mock_plate_optimum)
      expect 2 "$tool" --out
      : >"$dir/file"
      expect 1 "$tool" --out "$dir/file/optimum.csv"
      ;;
  esac
done

if [ "$failures" -eq 0 ]; then echo "tools: all checks passed ($# tools)"; fi
exit $((failures > 0))
