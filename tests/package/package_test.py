#!/usr/bin/env python3
"""The Pepper package (the service issue): manifest.xml under qipkg's rules, every behavior.xar,
the Python boxes (compile; every HoloNav method they call exists on the service), the libqi
adapter's registration against the service's method list, and the built .pkg's layout.

    package_test.py SOURCE_DIR HOLONAV_BINARY SHARED_DATA_DIR
"""

import os
import py_compile
import re
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET
import zipfile

SOURCE, BINARY, SHARED = sys.argv[1:4] if len(sys.argv) >= 4 else (None, None, None)


def service_methods():
    """The names in module/service/methods.h's kServiceMethods."""
    with open(os.path.join(SOURCE, "module/service/methods.h")) as f:
        text = f.read()
    table = text[text.index("kServiceMethods"):]
    return re.findall(r'\{"(\w+)",', table)


def box_scripts():
    """(behavior folder, box name, script) for every box with a script in every behavior.xar.
    The script is the CDATA section itself, as Choregraphe reads it (not the XML's whitespace
    around it)."""
    for folder in sorted(os.listdir(os.path.join(SOURCE, "behaviors"))):
        xar = os.path.join(SOURCE, "behaviors", folder, "behavior.xar")
        if not os.path.isfile(xar):
            continue
        ET.parse(xar)  # well-formed XML
        with open(xar) as f:
            text = f.read()
        for box in re.finditer(r'<Box name="([^"]*)".*?<!\[CDATA\[(.*?)\]\]>', text, re.S):
            if box.group(2).strip():
                yield folder, box.group(1), box.group(2)


def called_methods(script):
    """HoloNav methods a script calls: holonav.X( or service("HoloNav").X(."""
    return set(re.findall(r'(?:\bholonav|service\("HoloNav"\))\.(\w+)\(', script))


class Manifest(unittest.TestCase):
    def setUp(self):
        self.root = ET.parse(os.path.join(SOURCE, "manifest.xml")).getroot()

    def test_package_identity_and_requirements(self):
        self.assertEqual(self.root.tag, "package")
        self.assertRegex(self.root.get("uuid"), r"^[_\-a-z0-9]{1,50}$")
        self.assertRegex(self.root.get("version"), r"^\d+\.\d+\.\d+$")
        naoqi = self.root.find("requirements/naoqiRequirement")
        self.assertEqual(naoqi.get("minVersion"), "2.5")
        self.assertEqual(self.root.find("requirements/robotRequirement").get("model"), "JULIETTE")

    def test_every_behavior_exists_and_speaks_every_supported_language(self):
        languages = [l.text for l in self.root.findall("supportedLanguages/language")]
        self.assertIn("en_US", languages)
        paths = []
        for content in self.root.findall("contents/behaviorContent"):
            path = content.get("path")
            paths.append(os.path.basename(path))
            self.assertTrue(os.path.isfile(os.path.join(SOURCE, path, "behavior.xar")), path)
            self.assertIn(content.findtext("nature"), ("interactive", "solitary"))
            if content.findtext("nature") == "interactive":
                sentences = content.findall("triggerSentences/sentence")
                for language in languages:
                    self.assertTrue(any(s.get("lang") == language and s.text.strip() for s in sentences),
                                    "%s has no trigger sentence in %s" % (path, language))
        self.assertEqual(sorted(paths), ["calibrate-base", "calibrate-head", "navigate"])
        # The Choregraphe project lists the same behaviors.
        pml = ET.parse(os.path.join(SOURCE, "behaviors/holonav.pml")).getroot()
        self.assertEqual(sorted(d.get("src") for d in pml.iter("BehaviorDescription")), sorted(paths))

    def test_the_service_autoruns_an_executable_the_package_marks(self):
        services = self.root.findall("services/service")
        self.assertEqual(len(services), 1)
        self.assertEqual(services[0].get("autorun"), "true")
        command = services[0].get("execStart").split()
        self.assertEqual(command[0], "./bin/holonav")
        self.assertIn("--config", command)
        executables = [f.get("path") for f in self.root.findall("executableFiles/file")]
        self.assertEqual(executables, ["bin/holonav"])


class Behaviors(unittest.TestCase):
    def test_every_box_script_compiles(self):
        scripts = list(box_scripts())
        self.assertEqual(len(scripts), 3)
        with tempfile.TemporaryDirectory() as tmp:
            for folder, box, script in scripts:
                path = os.path.join(tmp, folder + ".py")
                with open(path, "w") as f:
                    f.write(script)
                py_compile.compile(path, doraise=True)
        py_compile.compile(os.path.join(SOURCE, "behaviors/lib/holonav_box.py"), doraise=True)

    def test_every_service_call_exists_on_the_service(self):
        methods = set(service_methods())
        self.assertEqual(len(methods), 9)
        calls = set()
        for folder, box, script in box_scripts():
            calls |= called_methods(script)
        with open(os.path.join(SOURCE, "behaviors/lib/holonav_box.py")) as f:
            calls |= called_methods(f.read())
        self.assertTrue({"calibrate", "getCalibration", "cancelCalibration", "navigateTo",
                         "getStatus", "stop"} <= calls, calls)
        self.assertEqual(calls - methods, set(), "calls to methods the service does not have")

    def test_the_qi_adapter_registers_exactly_the_service_methods(self):
        with open(os.path.join(SOURCE, "module/sdk/naoqi/holonav_qi.cc")) as f:
            text = f.read()
        registered = re.search(r"QI_REGISTER_OBJECT\(([^)]*)\)", text).group(1)
        names = [n.strip() for n in registered.split(",")][1:]
        self.assertEqual(names, service_methods())
        for name in names:
            self.assertRegex(text, r"\b%s\(" % name, "the adapter has no method " + name)


class Package(unittest.TestCase):
    def test_the_pkg_has_the_manifest_at_its_root_and_every_path_it_names(self):
        with tempfile.TemporaryDirectory() as out:
            subprocess.check_call([sys.executable, os.path.join(SOURCE, "module/tools/make_pkg.py"),
                                   "--source", SOURCE, "--binary", BINARY, "--map",
                                   os.path.join(SHARED, "maps/willow-2010-02-18-0.10.yaml"),
                                   "--out", out], stdout=subprocess.DEVNULL)
            pkgs = [f for f in os.listdir(out) if f.endswith(".pkg")]
            self.assertEqual(len(pkgs), 1)
            with zipfile.ZipFile(os.path.join(out, pkgs[0])) as pkg:
                names = set(pkg.namelist())
                manifest = ET.fromstring(pkg.read("manifest.xml"))
                for content in manifest.findall("contents/behaviorContent"):
                    self.assertIn(content.get("path") + "/behavior.xar", names)
                for f in manifest.findall("executableFiles/file"):
                    self.assertIn(f.get("path"), names)
                    mode = pkg.getinfo(f.get("path")).external_attr >> 16
                    self.assertTrue(mode & 0o111, "not executable")
                self.assertIn("web/index.html", names)
                self.assertIn("holonav.json", names)
                self.assertIn("maps/floor.yaml", names)
                self.assertIn("behaviors/lib/holonav_box.py", names)

    def test_a_missing_map_is_a_clear_error(self):
        with tempfile.TemporaryDirectory() as out:
            run = subprocess.run([sys.executable, os.path.join(SOURCE, "module/tools/make_pkg.py"),
                                  "--source", SOURCE, "--binary", BINARY, "--map", "/nonexistent.yaml",
                                  "--out", out], capture_output=True, text=True)
            self.assertEqual(run.returncode, 1)
            self.assertIn("/nonexistent.yaml", run.stderr)
            self.assertEqual(os.listdir(out), [])


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
