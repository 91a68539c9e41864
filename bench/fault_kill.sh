#!/usr/bin/env bash
# kill -9 of `armtrack record` (on the emulated board's pty) and of `armtrack demo` (the live
# pipeline, board in-process) at random moments, RUNS times each: the raw log must always
# convert, and it must hold everything received up to at most 100 ms before the kill (the time
# from its last write, its mtime, to the kill). Figures: bench/README.md, 'Faults'.
#
# Usage: bench/fault_kill.sh [ARMTRACK (default build/bin/armtrack)] [RUNS (default 50)]
set -u
exe=${1:-build/bin/armtrack}
runs=${2:-50}
work=$(mktemp -d /tmp/fault-kill-XXXXXX)
trap 'rm -rf "$work"' EXIT

report() {  # name, list of losses (ms), failures
  local name=$1 losses=$2 fails=$3
  sort -n <<<"$losses" | awk -v n="$name" -v f="$fails" '
    {a[NR]=$1} END {printf "%s: %d kills, %d logs that did not convert; loss at the kill (ms): median %.1f, max %.1f\n", n, NR, f, a[int((NR+1)/2)], a[NR]}'
}

kill_and_measure() {  # log file, pid → prints the loss in ms
  local log=$1 pid=$2
  # $EPOCHREALTIME (bash ≥ 5) is read without a fork, right before the kill: a `$(date)` forked
  # first would let the process write after the time was taken and give negative losses.
  local t_kill=$EPOCHREALTIME
  kill -9 "$pid"
  wait "$pid" 2>/dev/null
  local t_write
  t_write=$(stat -c %.9Y "$log")
  awk -v k="$t_kill" -v w="$t_write" 'BEGIN{printf "%.1f\n", (k-w)*1000}'
}

# --- record -------------------------------------------------------------------------------
losses=""; fails=0
for i in $(seq 1 "$runs"); do
  "$exe" emulate --seconds 30 > "$work/pty" 2>/dev/null & emu=$!
  for _ in $(seq 50); do [ -s "$work/pty" ] && break; sleep 0.05; done
  pty=$(head -1 "$work/pty")
  "$exe" record --port "$pty" --output "$work/r$i" 2>/dev/null & rec=$!
  sleep "$(awk -v s="$RANDOM" 'BEGIN{printf "%.3f", 1.5 + (s % 3500) / 1000}')"
  losses+="$(kill_and_measure "$work/r$i.atlog" "$rec")"$'\n'
  kill "$emu" 2>/dev/null; wait "$emu" 2>/dev/null
  if ! "$exe" convert --input "$work/r$i.atlog" --output "$work/c$i" > /dev/null 2>&1; then
    fails=$((fails + 1)); echo "record run $i: convert failed" >&2
  fi
  rm -f "$work"/r"$i".* "$work"/c"$i".*
done
report "record" "${losses%$'\n'}" "$fails"

# --- demo (serve's pipeline on the emulated board) ----------------------------------------
losses=""; fails=0
for i in $(seq 1 "$runs"); do
  mkdir -p "$work/d$i"
  "$exe" demo --http-port 0 --no-training --record-dir "$work/d$i" > /dev/null 2>&1 & demo=$!
  sleep "$(awk -v s="$RANDOM" 'BEGIN{printf "%.3f", 2 + (s % 4000) / 1000}')"
  log=$(ls "$work/d$i"/*.atlog 2>/dev/null | head -1)
  if [ -z "$log" ]; then kill -9 "$demo"; wait "$demo" 2>/dev/null; fails=$((fails + 1)); continue; fi
  losses+="$(kill_and_measure "$log" "$demo")"$'\n'
  if ! "$exe" convert --input "$log" --output "$work/dc$i" > /dev/null 2>&1; then
    fails=$((fails + 1)); echo "demo run $i: convert failed" >&2
  fi
  rm -rf "$work/d$i" "$work"/dc"$i".*
done
report "demo" "${losses%$'\n'}" "$fails"
