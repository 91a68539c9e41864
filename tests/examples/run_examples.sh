#!/usr/bin/env bash
# Runs the three example programs (examples/) and checks what they print.
# Usage: run_examples.sh ARMTRACK_EXE EXAMPLES_DIR
set -euo pipefail
armtrack="$1" ex="$2"
tmp="$(mktemp -d)"
demo_pid=""
cleanup() { [ -n "$demo_pid" ] && kill "$demo_pid" 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. orientation of a simulated single-IMU capture.
"$armtrack" simulate --scenario rotate-x90-y90 --seed 1 --output "$tmp/rot" >/dev/null 2>&1
"$ex/example_orient_csv" "$tmp/rot/imu.csv" > "$tmp/q.csv"
rows=$(($(wc -l < "$tmp/rot/imu.csv") - 1))
[ "$(head -1 "$tmp/q.csv")" = "t,qw,qx,qy,qz" ] || fail "orient_csv header"
[ "$(($(wc -l < "$tmp/q.csv") - 1))" = "$rows" ] || fail "orient_csv: one row per sample"
awk -F, 'NR > 1 { n = $2*$2 + $3*$3 + $4*$4 + $5*$5; if (n < 0.999 || n > 1.001) exit 1 }' "$tmp/q.csv" \
  || fail "orient_csv: quaternions not unit"
echo "orient_csv: $rows rows"

# 2. the arm tracker on a simulated rehabilitation session: it calibrates and prints hook poses.
"$armtrack" simulate --scenario rehab-session --seed 1 --output "$tmp/arm" >/dev/null 2>&1
"$ex/example_arm_from_recording" "$tmp/arm/imu.csv" "$tmp/arm/arm.json" > "$tmp/arm.txt" 2> "$tmp/arm.err"
grep -q "start protocol not found" "$tmp/arm.err" && fail "arm_from_recording did not calibrate"
lines=$(grep -c "hook (" "$tmp/arm.txt" || true)
[ "$lines" -gt 30 ] || fail "arm_from_recording printed $lines poses"
echo "arm_from_recording: $lines poses"

# 3. the stream client against a live demo on a free port.
token="examples-test-token-0123456789"
"$armtrack" demo --http-port 0 --token "$token" --seconds 60 > "$tmp/demo.out" 2>&1 &
demo_pid=$!
port=""
for _ in $(seq 1 200); do
  port=$(grep -oE 'http://127\.0\.0\.1:[0-9]+' "$tmp/demo.out" | head -1 | sed 's/.*://' || true)
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || { cat "$tmp/demo.out" >&2; fail "demo printed no URL"; }
timeout 60 "$ex/example_stream_client" "$port" "$token" 50 > "$tmp/stream.txt" || fail "stream_client failed"
[ "$(grep -c "hook" "$tmp/stream.txt")" = 50 ] || fail "stream_client: expected 50 poses"
echo "stream_client: 50 poses from port $port"
