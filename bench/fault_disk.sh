#!/usr/bin/env bash
# A full disk (a 256 KiB tmpfs; needs root to mount) and an unwritable record folder, for
# `armtrack record` and the live pipeline (`armtrack demo`): one clear error, tracking goes
# on, what was written converts. Figures: bench/README.md, 'Faults'.
#
# Usage: sudo bench/fault_disk.sh [ARMTRACK (default build/bin/armtrack)]
set -u
exe=$(realpath "${1:-build/bin/armtrack}")
work=$(mktemp -d /tmp/fault-disk-XXXXXX)
mnt="$work/small"
mkdir -p "$mnt"
if ! mount -t tmpfs -o size=256k tmpfs "$mnt"; then echo "cannot mount a tmpfs (root needed)"; exit 1; fi
trap 'umount "$mnt"; rm -rf "$work"' EXIT

echo "== record onto a full disk (256 KiB tmpfs), --duration 120 --reconnects 3"
"$exe" emulate --seconds 200 > "$work/pty" 2>/dev/null & emu=$!
for _ in $(seq 50); do [ -s "$work/pty" ] && break; sleep 0.05; done
t0=$(date +%s.%N)
"$exe" record --port "$(head -1 "$work/pty")" --duration 120 --reconnects 3 --output "$mnt/s" \
  > "$work/rec.out" 2>&1
rc=$?
t1=$(date +%s.%N)
kill "$emu"; wait "$emu" 2>/dev/null
echo "exit code $rc after $(awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.1f", b-a}') s;" \
  "'reconnecting' lines: $(grep -c reconnecting "$work/rec.out"); last line:"
tail -1 "$work/rec.out"
ls -l "$mnt" | tail -n +2
"$exe" convert --input "$mnt/s.atlog" --output "$work/c" 2>&1 | tail -1
echo "converted rows: $(($(grep -vc '^#' "$work/c.csv") - 1))"
rm -f "$mnt"/*

echo "== demo recording onto a full disk (256 KiB tmpfs), 40 s"
"$exe" demo --http-port 0 --no-training --seconds 40 --record-dir "$mnt" > /dev/null 2> "$work/demo.err"
echo "exit code $?; lines:"
grep -E "NOT RECORD|write failed" "$work/demo.err" | cut -c1-220
grep "armtrack demo: streaming" "$work/demo.err" | tail -1 | cut -c1-160
log=$(ls "$mnt"/*.atlog | head -1)
ls -l "$log"
"$exe" convert --input "$log" --output "$work/dc" 2>&1 | tail -1
echo "converted rows: $(($(grep -vc '^#' "$work/dc.csv") - 1))"
rm -f "$mnt"/*

echo "== demo with an unwritable record folder (a path under a regular file), 10 s"
touch "$work/a-file"
"$exe" demo --http-port 0 --no-training --seconds 10 --record-dir "$work/a-file/sessions" \
  > /dev/null 2> "$work/demo2.err"
echo "exit code $?; lines:"
grep -E "NOT RECORD" "$work/demo2.err" | cut -c1-220
grep "armtrack demo: streaming" "$work/demo2.err" | tail -1 | cut -c1-160
