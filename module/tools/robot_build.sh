#!/usr/bin/env bash
# Builds HoloNav for Pepper's head and packages it: NAOqi 2.5 runs a 32-bit x86 (i686) userland
# with a glibc and libstdc++ older than Debian 12's, and Aldebaran's cross toolchain (gcc 4.9.2)
# cannot compile C++17 (docs/naoqi.md). So the build happens in a Debian 12 i386 root made with
# debootstrap, with Debian's own i386 libraries, and the package carries every library the
# binary loads, glibc and its loader included; bin/holonav starts the binary through that loader,
# so the robot's own glibc is never used.
#
#   robot_build.sh SOURCE_DIR MAP_YAML OUT_DIR
#
# The root is made once per machine, outside the build tree: ${HOLONAV_ROBOT_ROOT:-
# ~/.cache/holonav/root-bookworm-i386-<key>}, key = the package list; a stamp written last marks
# it complete. The build tree (and libqi's cache) live inside it. Needs root (debootstrap, chroot,
# mount namespaces). Environment: HOLONAV_DEBIAN_MIRROR (default http://deb.debian.org/debian),
# JOBS.
set -euo pipefail
SOURCE=$(cd "$1" && pwd) MAP=$(realpath "$2") OUT=$(mkdir -p "$3" && cd "$3" && pwd)
JOBS=${JOBS:-$(nproc)}
MIRROR=${HOLONAV_DEBIAN_MIRROR:-http://deb.debian.org/debian}
log() { echo "[robot-build] $*" >&2; }

if [ "$(id -u)" -ne 0 ]; then
  echo "robot_build.sh: building in an i386 root needs root (debootstrap, chroot); run it as root" >&2
  exit 1
fi

# What the build needs inside the root: the same Debian packages as ./run's BUILD_PACKAGES
# (without the test-only ones), plus patchelf for the package's run paths.
PACKAGES=(cmake make g++ pkg-config ccache python3 patchelf file
  libeigen3-dev libceres-dev libboost-dev nlohmann-json3-dev libompl-dev libopencv-dev libssl-dev
  libboost-atomic-dev libboost-chrono-dev libboost-date-time-dev libboost-filesystem-dev
  libboost-program-options-dev libboost-random-dev libboost-regex-dev libboost-thread-dev
  libboost-locale-dev libboost-system-dev zlib1g-dev git ca-certificates)
key=$(printf '%s\n' bookworm i386 "${PACKAGES[@]}" | sha256sum | cut -c1-12)
CACHE=${XDG_CACHE_HOME:-$HOME/.cache}/holonav
SYSROOT=${HOLONAV_ROBOT_ROOT:-$CACHE/root-bookworm-i386-$key}
STAMP=$SYSROOT/.holonav-root.stamp

make_root() {
  command -v debootstrap >/dev/null || { log "installing debootstrap"; apt-get install -y -qq debootstrap >/dev/null; }
  local tmp=$SYSROOT.partial
  rm -rf "$tmp"
  log "making a Debian 12 i386 root in $SYSROOT (once per machine)"
  debootstrap --arch=i386 --variant=minbase bookworm "$tmp" "$MIRROR" >"$OUT/debootstrap.log" 2>&1 ||
    { tail -20 "$OUT/debootstrap.log" >&2; log "debootstrap failed (log: $OUT/debootstrap.log)"; exit 1; }
  log "installing the build's i386 packages in it"
  in_root "$tmp" "export DEBIAN_FRONTEND=noninteractive; apt-get update -qq &&
    apt-get install -y -qq --no-install-recommends ${PACKAGES[*]} >/dev/null && apt-get clean"
  date -u +%FT%TZ >"$tmp/.holonav-root.stamp"
  rm -rf "$SYSROOT" && mv "$tmp" "$SYSROOT"
}

# Runs a shell command inside the root as a 32-bit process (linux32: uname says i686), in a
# private mount namespace, so the bind mounts vanish with it.
in_root() {
  local root=$1 cmd=$2
  unshare --mount --fork bash -c '
    set -e; root=$1
    mount -t proc proc "$root/proc"
    mount --bind /dev "$root/dev"
    cp /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
    if [ -n "${SRC:-}" ]; then
      mkdir -p "$root/work/src" "$root/work/shared" "$root/work/out"
      mount --bind "$SRC" "$root/work/src"
      [ -d "$SRC/../shared" ] && mount --bind -o ro "$SRC/../shared" "$root/work/shared"
      mount --bind "$OUTDIR" "$root/work/out"
    fi
    exec chroot "$root" /usr/bin/env -i HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 \
      linux32 bash -c "$2"' _ "$root" "$cmd"
}

[ -f "$STAMP" ] || make_root
log "root: $SYSROOT ($(cat "$STAMP"))"

# The build, inside the root (warnings stay errors but one: GCC 12 on i686 reports a false
# -Warray-bounds inside Boost.Beast's zlib tables, Boost 1.74's inflate_stream.ipp): the source and ../shared (libqi's tarball) bind-mounted, the build
# tree and libqi's cache kept in the root, so a second run is incremental.
log "building holonav for i686 (NAOqi adapter on, no tests) in the root"
export SRC=$SOURCE OUTDIR=$OUT
# The map (YAML and image) where the root sees it.
rm -rf "$OUT/map" && mkdir -p "$OUT/map" && cp "$MAP" "$OUT/map/"
image=$(sed -n 's/^image:[[:space:]]*//p' "$MAP" | head -1)
[ -n "$image" ] && cp "$(dirname "$MAP")/$image" "$OUT/map/"
in_root "$SYSROOT" "set -e
  libqi_source=/work/shared/third_party/libqi-4.0.5.tar.gz
  [ -f \$libqi_source ] && source_arg=-DHOLONAV_LIBQI_SOURCE=\$libqi_source || source_arg=
  cmake -S /work/src -B /build -DCMAKE_BUILD_TYPE=Release -DHOLONAV_WITH_NAOQI=ON \
    -DHOLONAV_BUILD_TESTS=OFF -DHOLONAV_BUILD_BENCHMARKS=OFF -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
    -DCMAKE_CXX_FLAGS=-Wno-error=array-bounds \$source_arg >/work/out/configure.log 2>&1 ||
    { tail -30 /work/out/configure.log; exit 1; }
  cmake --build /build --target holonav -j $JOBS >/work/out/build.log 2>&1 ||
    { grep -B2 -A10 'error' /work/out/build.log | head -60; exit 1; }
  echo \"[robot-build] built: \$(file -b /build/module/holonav | cut -d, -f1-2)\"
  python3 /work/src/module/tools/make_pkg.py --source /work/src --binary /build/module/holonav \
    --map /work/out/map/$(basename "$MAP") --out /work/out --bundle-libs --bundle-glibc"

# The check, on this machine outside the root: the package's holonav must run with no i386
# library of the system's at all (Debian's 32-bit glibc, libc6-i386, hidden when present), as on
# a robot whose glibc is older than the one it was built with.
pkg=$(ls -t "$OUT"/holonav-*.pkg | head -1)
empty=$OUT/no-system-libraries && mkdir -p "$empty"
hide=()
for dir in /lib32 /usr/lib32 /usr/lib/i386-linux-gnu /lib/i386-linux-gnu; do
  [ -d "$dir" ] && [ ! -L "$dir" ] && hide+=("$dir=$empty")
done
log "checking $pkg: runs here with the system's 32-bit libraries hidden (${#hide[@]} folders)"
bash "$SOURCE/tests/package/run_packaged.sh" "$pkg" "$OUT/check" "${hide[@]}"
# And over qi: the packaged i686 holonav --robot against this machine's x86-64 fake NAOqi (the
# simulated Pepper; tests/naoqi/remote_test.py: calibration, a 9 m leg, NAOqi killed and back),
# when the PC build (HOLONAV_HOST_BUILD, default SOURCE/build) has the fake.
HOST_BUILD=${HOLONAV_HOST_BUILD:-$SOURCE/build}
if [ -x "$HOST_BUILD/module/holonav-fake-naoqi" ]; then
  log "checking the packaged holonav --robot over qi against $HOST_BUILD's fake NAOqi"
  mounts=""  # the same 32-bit folders hidden
  for pair in "${hide[@]}"; do mounts+="mount --bind '${pair#*=}' '${pair%%=*}' || exit 1; "; done
  unshare --mount bash -c "$mounts python3 '$SOURCE/tests/naoqi/remote_test.py' '$HOST_BUILD' '$OUT/remote' \
      --package '$OUT/check/pkg' --report '$OUT/remote-report.json'" || { log "FAIL: over qi"; exit 1; }
else
  log "not checked over qi: no $HOST_BUILD/module/holonav-fake-naoqi (./run build makes it)"
fi
cp "$pkg" "$OUT/holonav-robot-i686.pkg"
log "the robot's package: $OUT/holonav-robot-i686.pkg ($(du -h "$OUT/holonav-robot-i686.pkg" | cut -f1))"
