#!/usr/bin/env bash
# The package's bundled libraries (make_pkg.py --bundle-libs) are all bin/holonav needs beside
# glibc: with every other system library hidden (a private mount namespace in which the system's
# library folder holds glibc's files only), the packaged holonav resolves each library from the
# package's lib/ and runs the simulated system for 2 s of robot time.
#   bundle_test.sh SOURCE_DIR HOLONAV_BINARY MAP_YAML WORK_DIR
# Exit status: 0 passed, 1 failed, 77 skipped (not root, or no mount namespaces here).
set -euo pipefail
SOURCE=$1 BINARY=$2 MAP=$3 WORK=$4
if [ "$(id -u)" -ne 0 ] || ! unshare --mount true 2>/dev/null; then
  echo "skipped: hiding the system's libraries needs root and mount namespaces"
  exit 77
fi
LIBDIR=/usr/lib/x86_64-linux-gnu
rm -rf "$WORK" && mkdir -p "$WORK/pkg" "$WORK/glibc-only" "$WORK/state"
python3 "$SOURCE/module/tools/make_pkg.py" --source "$SOURCE" --binary "$BINARY" --map "$MAP" \
  --out "$WORK" --bundle-libs >/dev/null
(cd "$WORK/pkg" && python3 -m zipfile -e "$WORK"/holonav-*.pkg .)
chmod +x "$WORK/pkg/bin/holonav"
# glibc's own files (and its name-service modules): what every Linux system has.
for f in "$LIBDIR"/{libc.so.6,libm.so.6,libpthread.so.0,libdl.so.2,librt.so.1,libresolv.so.2,libmvec.so.1,ld-linux-x86-64.so.2,libnss_files.so.2,libnss_dns.so.2}; do
  [ -e "$f" ] && cp -L "$f" "$WORK/glibc-only/"
done
bundled=$(ls "$WORK/pkg/lib" | wc -l)
# Inside the namespace only this bash (already loaded) and holonav run: every other program
# would need the libraries that are hidden.
unshare --mount bash -c "
  mount --bind '$WORK/glibc-only' '$LIBDIR' || exit 1
  LD_TRACE_LOADED_OBJECTS=1 '$WORK/pkg/bin/holonav' > '$WORK/trace.txt' 2>&1
  '$WORK/pkg/bin/holonav' --sim --fast --seconds 2 --no-companion --port 0 --http-port 0 \
    --map '$WORK/pkg/maps/floor.yaml' --state-dir '$WORK/state' > '$WORK/run.log' 2>&1
  echo \$? > '$WORK/run.rc'
"
if grep -q "not found" "$WORK/trace.txt"; then
  echo "FAIL: with the system's libraries hidden:"; grep "not found" "$WORK/trace.txt"; exit 1
fi
# From the package (bin/../lib through the run path) or glibc's from the system (/lib -> /usr/lib).
glibc_re="^(/usr)?/lib/x86_64-linux-gnu/"
outside=$(awk '/=>/ {print $3}' "$WORK/trace.txt" | grep -v -E "^$WORK/pkg/(bin/\.\./)?lib/" \
          | grep -v -E "$glibc_re" || true)
if [ -n "$outside" ]; then echo "FAIL: loaded from elsewhere: $outside"; exit 1; fi
from_system=$(awk '/=>/ {print $3}' "$WORK/trace.txt" | grep -c -E "$glibc_re" || true)
echo "every library but glibc's ($from_system) from the package's lib/ ($bundled bundled)"
if [ "$(cat "$WORK/run.rc")" != 0 ] || ! grep -q "the bridge listens" "$WORK/run.log"; then
  echo "FAIL: the packaged holonav did not run:"; cat "$WORK/run.log"; exit 1
fi
echo "the packaged holonav ran its simulation with the system's libraries hidden"
