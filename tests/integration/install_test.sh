#!/usr/bin/env bash
# The install test (ctest labels integration, install): `cmake --install` into a scratch prefix,
# and the .deb built by cpack unpacked into a scratch root. Each installed armtrack runs
# `armtrack demo` from a folder no build step knows and must serve the viewer, every /vendor/
# module the pages import, and embed uPlot in an HTML report; with the installed web/ removed it
# must fail with a one-line error instead of falling back to the source tree.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR   ($CMAKE / $CPACK: the tools, default from PATH)
set -euo pipefail
build=$(realpath "$1")
src=$(realpath "$2")
tmp=$(mktemp -d "${TMPDIR:-/tmp}/armtrack-install-XXXXXX")
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Nothing from the environment may point the binary at the source tree.
unset ARMTRACK_WEB ARMTRACK_NODE_MODULES ARMTRACK_UPLOT_DIR
cd "$tmp"

# ---- cmake --install into a prefix, then moved: its final path is known to no build step.
"${CMAKE:-cmake}" --install "$build" --prefix "$tmp/staged" >/dev/null
grep -qxF "ExecStart=$tmp/staged/bin/armtrack serve \$ARMTRACK_SERVE_ARGS" \
  "$tmp/staged/lib/systemd/user/armtrack.service" || fail "unit's ExecStart is not the prefix's binary"
mv "$tmp/staged" "$tmp/prefix"
for f in bin/armtrack share/armtrack/web/index.html share/armtrack/node_modules/three/LICENSE \
         share/doc/armtrack/README.md share/doc/armtrack/install.md; do
  [ -e "$tmp/prefix/$f" ] || fail "cmake --install did not install $f"
done

# ---- The Debian package, built once, in the background while the prefix's demo runs.
"${CPACK:-cpack}" -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/pkg" >"$tmp/cpack.log" 2>&1 &
cpack_pid=$!
pids+=("$cpack_pid")

# The /vendor/ URLs the installed pages import (viewer.js, index.html).
mapfile -t modules < <(grep -oh "/vendor/[A-Za-z0-9_./-]*" "$tmp/prefix/share/armtrack/web/"* | sort -u)
[ ${#modules[@]} -ge 3 ] || fail "found only ${#modules[@]} /vendor/ imports in web/"

# run_demo NAME EXE: `armtrack demo` for 10 s; the viewer page, viewer.js and every module must
# be served while it runs, and it must end with exit code 0.
run_demo() {
  local name=$1 exe=$2 url="" i pid
  "$exe" demo --seconds 10 --http-port 0 --record-dir "$tmp/rec-$name" >"$tmp/$name.out" \
    2>"$tmp/$name.err" &
  pid=$!
  pids+=("$pid")
  for i in $(seq 200); do
    url=$(sed -n 's/^viewer: //p' "$tmp/$name.out")
    [ -n "$url" ] && break
    kill -0 "$pid" 2>/dev/null || { cat "$tmp/$name.err" >&2; fail "$name: demo exited before serving"; }
    sleep 0.1
  done
  [ -n "$url" ] || fail "$name: no viewer URL after 20 s"
  local base=${url%%/\?*} token=${url##*token=}
  get() { curl -fsS --max-time 10 -H "Authorization: Bearer $token" -o "$tmp/$name.body" "$base$1"; }
  get / || fail "$name: GET / failed"
  grep -q "<title>armtrack" "$tmp/$name.body" || fail "$name: / is not the viewer page"
  get /viewer.js || fail "$name: GET /viewer.js failed"
  for m in "${modules[@]}"; do
    get "$m" || fail "$name: GET $m failed"
    [ -s "$tmp/$name.body" ] || fail "$name: $m is empty"
  done
  get /vendor/three/build/three.module.js
  grep -q "const REVISION = '" "$tmp/$name.body" || fail "$name: three.module.js is not three.js"
  wait "$pid" || { cat "$tmp/$name.err" >&2; fail "$name: demo exited with an error"; }
  echo "$name: $exe served the viewer, viewer.js and ${#modules[@]} modules"
}
run_demo prefix "$tmp/prefix/bin/armtrack"

wait "$cpack_pid" || { cat "$tmp/cpack.log" >&2; fail "cpack -G DEB failed"; }
debs=("$tmp"/pkg/armtrack_*.deb)
[ -f "${debs[0]}" ] || fail "no armtrack_*.deb in $tmp/pkg"
deb=${debs[0]}
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
[ -n "$depends" ] || fail "the .deb has an empty Depends field"
for lib in libhdf5 libmosquitto liblo libssl libfftw3 libstdc++6; do
  [[ "$depends" == *"$lib"* ]] || fail "Depends does not name $lib"
done
[ "$(dpkg-deb -f "$deb" Package)" = armtrack ] || fail "package name is not armtrack"
[ -n "$(dpkg-deb -f "$deb" Maintainer)" ] || fail "no Maintainer"
[ -n "$(dpkg-deb -f "$deb" Section)" ] || fail "no Section"
# Unpacked, not installed (the test runs unprivileged).
dpkg-deb -x "$deb" "$tmp/root"
[ -x "$tmp/root/usr/bin/armtrack" ] || fail "the .deb does not install /usr/bin/armtrack"
[ -f "$tmp/root/usr/share/armtrack/web/index.html" ] || fail "the .deb has no /usr/share/armtrack/web"
grep -qxF 'ExecStart=/usr/bin/armtrack serve $ARMTRACK_SERVE_ARGS' \
  "$tmp/root/usr/lib/systemd/user/armtrack.service" || fail "the .deb's unit does not run /usr/bin/armtrack"
run_demo deb "$tmp/root/usr/bin/armtrack"

# ---- An HTML report from the installed binary embeds the installed uPlot.
awk 'BEGIN { srand(1); for (i = 0; i < 1000; ++i) print rand() - 0.5 }' >"$tmp/freq.txt"
"$tmp/prefix/bin/armtrack" allan --input "$tmp/freq.txt" --rate 1 --output "$tmp/allan.csv" \
  --plot "$tmp/allan.html" >"$tmp/allan.log" 2>&1 || { cat "$tmp/allan.log" >&2; fail "allan --plot failed"; }
grep -q "uPlot" "$tmp/allan.html" || fail "the report page has no uPlot"

# ---- Without its installed viewer the binary fails with one line; the source tree stays unused.
cp -a "$tmp/prefix" "$tmp/broken"
rm -r "$tmp/broken/share/armtrack/web"
set +e
"$tmp/broken/bin/armtrack" demo --seconds 1 --http-port 0 --record-dir "$tmp/rec-broken" \
  >/dev/null 2>"$tmp/broken.err"
rc=$?
set -e
[ $rc -eq 1 ] || fail "demo without web/ exited with $rc, not 1"
[ "$(wc -l <"$tmp/broken.err")" -eq 1 ] || { cat "$tmp/broken.err" >&2; fail "not a one-line error"; }
grep -q "$tmp/broken/share/armtrack/web" "$tmp/broken.err" ||
  { cat "$tmp/broken.err" >&2; fail "the error does not name the installed web/"; }
echo "without web/: $(cat "$tmp/broken.err")"
[[ "$(cat "$tmp/broken.err")" != *"$src"* ]] || fail "the error names the source tree"
echo "PASS"
