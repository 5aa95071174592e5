#!/usr/bin/env python3
"""Builds HoloNav's Pepper package (.pkg) as qipkg lays it out: a zip with manifest.xml at its
root and every path the manifest names relative to that root.

    make_pkg.py --source DIR --binary build/module/holonav --map M.yaml --out DIR
                [--bundle-libs [--bundle-glibc]]

Contents: manifest.xml and holonav.pml (the Choregraphe project, next to it), behaviors/ (the Choregraphe project), web/ (the page), bin/holonav,
holonav.json (the robot's config, module/service/holonav.robot.json), maps/floor.yaml + .pgm.
With --bundle-libs, every shared library the binary loads except glibc's own (ldd's list) goes
into lib/, and bin/holonav and those libraries get the run path $ORIGIN/../lib and $ORIGIN
(patchelf), so the package runs where none of them is installed (tests/package/bundle_test.sh
checks that with the system's copies hidden). glibc stays the system's unless --bundle-glibc:
then glibc's libraries, its name-service modules and its loader go into lib/ as well, the binary
becomes bin/holonav.bin and bin/holonav is a shell script that starts it through lib/'s loader
with lib/ as the only library path, so a system with an older glibc (Pepper's NAOqi 2.5) never
lends it its own (module/tools/robot_build.sh; docs/naoqi.md). The manifest in the package then
also marks the loader executable.
Exit status: 0 written, 1 a file is missing, 2 bad usage. The package is written to a
temporary name and renamed, so a half-written .pkg never exists."""

import argparse
import os
import re
import shutil
import stat
import subprocess
import tempfile
import sys
import xml.etree.ElementTree as ET
import zipfile


def fail(message):
    print("make_pkg: " + message, file=sys.stderr)
    sys.exit(1)


# glibc's own libraries (and the loader): the system's, never bundled.
GLIBC = {"libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "librt.so.1",
         "libresolv.so.2", "libutil.so.1", "libanl.so.1", "libnsl.so.1", "libmvec.so.1",
         "ld-linux-x86-64.so.2", "ld-linux.so.2", "linux-vdso.so.1", "linux-gate.so.1"}


def shared_libraries(binary, with_glibc=False):
    """(soname, path) of every library the binary loads (ldd: transitive), but glibc's unless
    `with_glibc`; then glibc's loader (ldd's line without "=>") too."""
    try:
        out = subprocess.run(["ldd", binary], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as error:
        fail("ldd %s: %s" % (binary, error))
    libs = []
    for line in out.splitlines():
        m = re.match(r"\s*(\S+)\s+=>\s+(\S+)\s+\(", line)
        loader = re.match(r"\s*(/\S*/(ld-linux[^/\s]*))\s+\(", line)
        if m and (with_glibc or m.group(1) not in GLIBC):
            libs.append((m.group(1), m.group(2)))
        elif loader and with_glibc:
            libs.append((loader.group(2), loader.group(1)))
        elif "not found" in line:
            fail("%s: a library is not found: %s" % (binary, line.strip()))
    return libs


# glibc loads these itself (getaddrinfo, getpwnam): not in ldd's list, bundled with glibc.
NSS_MODULES = ("libnss_files.so.2", "libnss_dns.so.2")

# bin/holonav with --bundle-glibc. LOADER is the loader's name (ld-linux.so.2 on i686).
WRAPPER = """#!/bin/sh
# Starts holonav.bin through the glibc it was built with, in ../lib, never the system's (an
# older one on Pepper's NAOqi 2.5): its loader, with ../lib as the only library path.
here=$(cd "$(dirname "$0")" && pwd)
exec "$here/../lib/LOADER" --library-path "$here/../lib" "$here/holonav.bin" "$@"
"""


def with_executables(manifest_path, executables):
    """manifest.xml's text with <executableFiles> listing `executables` (PackageManager sets the
    executable bit on those files only)."""
    with open(manifest_path) as f:
        text = f.read()
    entries = "".join('\n        <file path="%s" />' % path for path in executables)
    text, count = re.subn(r"<executableFiles>.*?\n(\s*)</executableFiles>",
                          lambda m: "<executableFiles>" + entries + "\n" + m.group(1) +
                          "</executableFiles>", text, flags=re.S)
    if count != 1:
        fail("%s has no single <executableFiles> element" % manifest_path)
    return text


def with_run_path(path, run_path, workdir):
    """A copy of `path` whose RUNPATH is `run_path` (patchelf)."""
    copy = os.path.join(workdir, os.path.basename(path))
    shutil.copyfile(path, copy)
    os.chmod(copy, 0o755)
    try:
        subprocess.run(["patchelf", "--set-rpath", run_path, copy], check=True,
                       capture_output=True, text=True)
    except (OSError, subprocess.CalledProcessError) as error:
        fail("patchelf %s: %s" % (path, getattr(error, "stderr", error)))
    return copy


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", required=True, help="the repository root")
    parser.add_argument("--binary", required=True, help="the holonav executable")
    parser.add_argument("--map", required=True, help="the floor map (map_server YAML)")
    parser.add_argument("--out", required=True, help="folder for holonav-<version>.pkg")
    parser.add_argument("--bundle-libs", action="store_true",
                        help="carry the binary's shared libraries (but glibc) in lib/")
    parser.add_argument("--bundle-glibc", action="store_true",
                        help="with --bundle-libs: glibc and its loader too, started by bin/holonav")
    args = parser.parse_args()
    if args.bundle_glibc and not args.bundle_libs:
        parser.error("--bundle-glibc needs --bundle-libs")
    workdir = tempfile.mkdtemp(prefix="holonav-pkg-")

    manifest_path = os.path.join(args.source, "manifest.xml")
    try:
        manifest = ET.parse(manifest_path).getroot()
    except (OSError, ET.ParseError) as error:
        fail("cannot read %s: %s" % (manifest_path, error))
    version = manifest.get("version", "")
    files = {"manifest.xml": manifest_path,
             "holonav.pml": os.path.join(args.source, "holonav.pml"),
             "holonav.json": os.path.join(args.source, "module/service/holonav.robot.json"),
             "bin/holonav": args.binary}
    for folder in ("behaviors", "web"):
        root = os.path.join(args.source, folder)
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = [d for d in dirnames if d not in ("__pycache__", "node_modules")]
            for name in filenames:
                full = os.path.join(dirpath, name)
                files[os.path.relpath(full, args.source)] = full
    # The map and its image (the YAML's `image:` relative to the YAML).
    try:
        with open(args.map) as f:
            yaml_text = f.read()
    except OSError as error:
        fail("cannot read the map %s: %s" % (args.map, error))
    image = re.search(r"^image:\s*(\S+)", yaml_text, re.M)
    if not image:
        fail("%s has no image: line" % args.map)
    image_name = os.path.basename(image.group(1))
    files["maps/floor.yaml"] = None  # written with the image renamed
    files["maps/" + image_name] = os.path.join(os.path.dirname(args.map), image.group(1))

    for arc, path in files.items():
        if path is not None and not os.path.isfile(path):
            fail("%s (for %s) is missing" % (path, arc))
    executables = ["bin/holonav"]
    manifest_text = None  # the manifest as it is, unless the executables change
    if args.bundle_libs:
        loader = None
        for soname, path in shared_libraries(args.binary, args.bundle_glibc):
            if soname in GLIBC:  # glibc's own files as they are: no run path in the loader
                files["lib/" + soname] = path
                loader = soname if soname.startswith("ld-linux") else loader
            else:
                files["lib/" + soname] = with_run_path(path, "$ORIGIN", workdir)
        files["bin/holonav"] = with_run_path(args.binary, "$ORIGIN/../lib", workdir)
        if args.bundle_glibc:
            if loader is None:
                fail("%s: ldd names no loader to bundle" % args.binary)
            libc_dir = os.path.dirname(files["lib/libc.so.6"])
            for name in NSS_MODULES:
                if os.path.isfile(os.path.join(libc_dir, name)):
                    files["lib/" + name] = os.path.join(libc_dir, name)
            files["bin/holonav.bin"] = files["bin/holonav"]
            files["bin/holonav"] = os.path.join(workdir, "holonav-wrapper")
            with open(files["bin/holonav"], "w") as f:
                f.write(WRAPPER.replace("LOADER", loader))
            executables.append("lib/" + loader)
            manifest_text = with_executables(manifest_path, executables)
    os.makedirs(args.out, exist_ok=True)
    target = os.path.join(args.out, "holonav-%s.pkg" % version)
    temporary = target + ".tmp-%d" % os.getpid()
    with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as pkg:
        for arc, path in sorted(files.items()):
            if arc == "maps/floor.yaml":
                pkg.writestr(arc, re.sub(r"^image:\s*\S+", "image: " + image_name, yaml_text,
                                         flags=re.M))
                continue
            if arc == "manifest.xml" and manifest_text is not None:
                pkg.writestr(arc, manifest_text)
                continue
            info = zipfile.ZipInfo.from_file(path, arc)
            info.compress_type = zipfile.ZIP_DEFLATED
            if arc.startswith("bin/") or arc in executables:
                # A regular file, rwxr-xr-x, made on Unix: what unzip and PackageManager read.
                info.external_attr = (stat.S_IFREG | 0o755) << 16
                info.create_system = 3
            with open(path, "rb") as f:
                pkg.writestr(info, f.read())
    os.replace(temporary, target)
    shutil.rmtree(workdir, ignore_errors=True)
    print(target)


if __name__ == "__main__":
    main()
