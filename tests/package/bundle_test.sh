#!/usr/bin/env bash
# The package's bundled libraries (make_pkg.py --bundle-libs) are all bin/holonav needs beside
# glibc: with every other system library hidden (the system's library folder replaced by one
# that holds glibc's files only), the packaged holonav resolves each library from the package's
# lib/ and runs the simulated system (run_packaged.sh). With --bundle-glibc as well (what the
# robot's package does), glibc too comes from the package: its loader resolves every library,
# libc's included, from lib/.
#   bundle_test.sh SOURCE_DIR HOLONAV_BINARY MAP_YAML WORK_DIR [--bundle-glibc]
# Exit status: 0 passed, 1 failed, 77 skipped (not root, or no mount namespaces here).
set -euo pipefail
SOURCE=$1 BINARY=$2 MAP=$3 WORK=$4 GLIBC=${5:-}
LIBDIR=/usr/lib/x86_64-linux-gnu
rm -rf "$WORK" && mkdir -p "$WORK/glibc-only"
python3 "$SOURCE/module/tools/make_pkg.py" --source "$SOURCE" --binary "$BINARY" --map "$MAP" \
  --out "$WORK" --bundle-libs $GLIBC >/dev/null
# glibc's own files (and its name-service modules): what every Linux system has, and what the
# /bin/sh that starts a --bundle-glibc package needs.
for f in "$LIBDIR"/{libc.so.6,libm.so.6,libpthread.so.0,libdl.so.2,librt.so.1,libresolv.so.2,libmvec.so.1,ld-linux-x86-64.so.2,libnss_files.so.2,libnss_dns.so.2}; do
  [ -e "$f" ] && cp -L "$f" "$WORK/glibc-only/"
done
[ -z "$GLIBC" ] && export ALLOW_RE="^(/usr)?/lib(64)?/(x86_64-linux-gnu/)?(libc|libm|libpthread|libdl|librt|libresolv|libmvec|ld-linux-x86-64)\.so"
exec bash "$SOURCE/tests/package/run_packaged.sh" "$(ls "$WORK"/holonav-*.pkg)" "$WORK" \
  "$LIBDIR=$WORK/glibc-only"
