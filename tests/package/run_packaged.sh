#!/usr/bin/env bash
# Unpacks a HoloNav package and runs its bin/holonav with system library folders hidden: in a
# private mount namespace each HIDE folder is replaced by REPLACEMENT (an empty folder hides it
# entirely). Checks that every library the binary loads resolves from the package's lib/ (or,
# when ALLOW_RE is set, from a path that regex matches: glibc's own, for a package that leaves
# glibc to the system) and that the packaged holonav, with the package's own config (its map and
# web page), runs the simulated system for 2 s of robot time.
#   run_packaged.sh PACKAGE WORK_DIR HIDE=REPLACEMENT...
# Exit status: 0 passed, 1 failed, 77 skipped (not root, or no mount namespaces here).
set -euo pipefail
PKG=$1 WORK=$2; shift 2
if [ "$(id -u)" -ne 0 ] || ! unshare --mount true 2>/dev/null; then
  echo "skipped: hiding the system's libraries needs root and mount namespaces"
  exit 77
fi
rm -rf "$WORK/pkg" "$WORK/state" && mkdir -p "$WORK/pkg" "$WORK/state"
(cd "$WORK/pkg" && python3 -m zipfile -e "$PKG" .)
chmod +x "$WORK/pkg/bin/"* "$WORK"/pkg/lib/ld-linux* 2>/dev/null || true
mounts=""
for pair in "$@"; do mounts+="mount --bind '${pair#*=}' '${pair%%=*}' || exit 1; "; done
if [ -f "$WORK/pkg/bin/holonav.bin" ]; then  # glibc bundled: ask the package's own loader
  trace="$(ls "$WORK"/pkg/lib/ld-linux*) --library-path '$WORK/pkg/lib' --list '$WORK/pkg/bin/holonav.bin'"
else
  trace="LD_TRACE_LOADED_OBJECTS=1 '$WORK/pkg/bin/holonav'"
fi
# The package's own config (map, web page relative to it), with the robot's state folder
# (/home/nao/...) moved into WORK_DIR/state.
sed "s|/home/nao/.local/share/holonav|$WORK/state|g" "$WORK/pkg/holonav.json" > "$WORK/pkg/holonav-check.json"
# Inside the namespace only this bash (already loaded), the package's own /bin/sh wrapper and
# holonav run: another program could need what is hidden.
unshare --mount bash -c "
  $mounts
  $trace > '$WORK/trace.txt' 2>&1
  '$WORK/pkg/bin/holonav' --sim --config '$WORK/pkg/holonav-check.json' --fast --seconds 2 \
    --no-companion --port 0 --http-port 0 > '$WORK/run.log' 2>&1
  echo \$? > '$WORK/run.rc'
"
if grep -q "not found" "$WORK/trace.txt" || ! grep -q "=>" "$WORK/trace.txt"; then
  echo "FAIL: with the system's libraries hidden:"; cat "$WORK/trace.txt"; exit 1
fi
paths=$(awk '/=>/ {print $3} /^\s*\/[^ ]*ld-linux/ {print $1}' "$WORK/trace.txt")
outside=$(echo "$paths" | grep -v -E "^$WORK/pkg/(bin/\.\./)?lib/" | grep -v -E "${ALLOW_RE:-^$}" || true)
if [ -n "$outside" ]; then echo "FAIL: loaded from elsewhere: $outside"; exit 1; fi
allowed=$( [ -n "${ALLOW_RE:-}" ] && echo "$paths" | grep -c -E "$ALLOW_RE" || echo 0)
echo "$(echo "$paths" | grep -c -E "^$WORK/pkg/") libraries from the package's lib/," \
     "$allowed from the system ($(ls "$WORK/pkg/lib" | wc -l) bundled)"
if [ "$(cat "$WORK/run.rc")" != 0 ] || ! grep -q "the bridge listens" "$WORK/run.log"; then
  echo "FAIL: the packaged holonav did not run:"; cat "$WORK/run.log"; exit 1
fi
echo "the packaged holonav ran its simulation with the system's libraries hidden"
