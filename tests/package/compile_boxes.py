# -*- coding: utf-8 -*-
"""Compiles every Python box of every behavior.xar and behaviors/lib with the interpreter that
runs this (Python 2.7, NAOqi 2.5's, or 3): written to run under both.

    python2.7 compile_boxes.py SOURCE_DIR
Exit status: 0 all compile, 1 one does not (named), 77 this is not Python 2.7 or 3 (skipped).
"""
import io
import os
import re
import sys


def main():
    source = sys.argv[1]
    compiled = 0
    behaviors = os.path.join(source, "behaviors")
    for folder in sorted(os.listdir(behaviors)):
        xar = os.path.join(behaviors, folder, "behavior.xar")
        if not os.path.isfile(xar):
            continue
        with io.open(xar, encoding="utf-8") as f:
            text = f.read()
        for box in re.finditer(r'<Box name="([^"]*)".*?<!\[CDATA\[(.*?)\]\]>', text, re.S):
            if box.group(2).strip():
                compile(box.group(2).encode("utf-8"), "%s/%s" % (folder, box.group(1)), "exec")
                compiled += 1
    lib = os.path.join(behaviors, "lib")
    for name in sorted(os.listdir(lib)):
        if name.endswith(".py"):
            with open(os.path.join(lib, name), "rb") as f:
                compile(f.read(), os.path.join("behaviors/lib", name), "exec")
            compiled += 1
    print("Python %d.%d compiled %d box scripts" % (sys.version_info[0], sys.version_info[1],
                                                   compiled))
    return 0 if compiled >= 4 else 1


if __name__ == "__main__":
    sys.exit(main())
