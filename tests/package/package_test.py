#!/usr/bin/env python3
"""The Pepper package (the service issue): manifest.xml under qipkg's rules, every behavior.xar,
the Python boxes (compile; every HoloNav method they call exists on the service), the libqi
adapter's registration against the service's method list, and the built .pkg's layout.

    package_test.py SOURCE_DIR HOLONAV_BINARY SHARED_DATA_DIR
"""

import importlib.util
import json
import os
import py_compile
import re
import stat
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
        # Pepper 1.8's model name, as Aldebaran's own Pepper packages give it.
        self.assertEqual(self.root.find("requirements/robotRequirement").get("model"), "JULIETTE_Y20")

    def test_descriptions_in_every_language_the_package_describes(self):
        languages = [l.text for l in self.root.findall("descriptionLanguages/language")]
        self.assertEqual(sorted(languages), ["en_US", "ja_JP"])
        for language in languages:
            texts = [d.text for d in self.root.findall("descriptions/description")
                     if d.get("lang") == language]
            self.assertTrue(texts and texts[0].strip(), "no description in " + language)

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
            # A behavior with trigger sentences can be started by voice: userRequestable.
            if content.findall("triggerSentences/sentence"):
                self.assertIsNotNone(content.find("userRequestable"), path + " is not userRequestable")
        self.assertEqual(sorted(paths), ["calibrate-base", "calibrate-head", "navigate"])

    def test_the_pml_lives_next_to_the_manifest_and_names_behaviors_from_there(self):
        # qipkg takes the .pml's folder as the package's root.
        self.assertFalse(os.path.exists(os.path.join(SOURCE, "behaviors/holonav.pml")))
        pml = ET.parse(os.path.join(SOURCE, "holonav.pml")).getroot()
        self.assertEqual(pml.find("Manifest").get("src"), "manifest.xml")
        behaviors = [c.get("path") for c in self.root.findall("contents/behaviorContent")]
        self.assertEqual(sorted(d.get("src") for d in pml.iter("BehaviorDescription")),
                         sorted(behaviors))
        for d in pml.iter("BehaviorDescription"):
            self.assertTrue(os.path.isfile(os.path.join(SOURCE, d.get("src"), d.get("xar"))))
        for f in pml.iter("File"):
            self.assertTrue(os.path.isfile(os.path.join(SOURCE, f.get("src"))), f.get("src"))

    def test_the_service_autoruns_an_executable_the_package_marks(self):
        services = self.root.findall("services/service")
        self.assertEqual(len(services), 1)
        self.assertEqual(services[0].get("autorun"), "true")
        command = services[0].get("execStart").split()
        self.assertEqual(command[0], "./bin/holonav")
        self.assertIn("--config", command)
        self.assertEqual(command[command.index("--robot") + 1], "tcp://127.0.0.1:9559")
        executables = [f.get("path") for f in self.root.findall("executableFiles/file")]
        self.assertEqual(executables, ["bin/holonav"])


def load_box_lib():
    spec = importlib.util.spec_from_file_location(
        "holonav_box", os.path.join(SOURCE, "behaviors/lib/holonav_box.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class FakeService(object):
    """A NAOqi service proxy that records calls; `fail` names methods that raise."""

    def __init__(self, log, name, answers=None, fail=()):
        self.log, self.name, self.answers, self.fail = log, name, answers or {}, fail

    def __getattr__(self, method):
        def call(*args):
            self.log.append((self.name, method) + args)
            if method in self.fail:
                raise RuntimeError("%s.%s failed" % (self.name, method))
            return self.answers.get(method)
        return call


class FakeSession(object):
    def __init__(self, services):
        self.services = services

    def service(self, name):
        if name not in self.services:
            raise RuntimeError("no service " + name)
        return self.services[name]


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

    def test_stopping_a_behavior_stops_the_robot(self):
        for folder, box, script in box_scripts():
            for handler in ("onUnload", "onInput_onStop"):
                body = re.search(r"def %s\(self\):\n(.*?)(?=\n    def |\Z)" % handler, script, re.S)
                self.assertIsNotNone(body, "%s has no %s" % (folder, handler))
                self.assertIn("stop_robot(self.session(), calibrating=%s)"
                              % ("False" if folder == "navigate" else "True"), body.group(1),
                              "%s.%s does not stop the robot" % (folder, handler))

    def test_no_link_from_the_root_boxs_on_stop_into_the_diagram(self):
        for folder in ("calibrate-base", "calibrate-head", "navigate"):
            root = ET.parse(os.path.join(SOURCE, "behaviors", folder, "behavior.xar")).getroot()
            box = root.find("{*}Box")
            on_stop = [i.get("id") for i in box.findall("{*}Input") if i.get("name") == "onStop"]
            self.assertEqual(len(on_stop), 1)
            for link in box.iter("{*}Link"):
                self.assertFalse(link.get("outputowner") == "0" and
                                 link.get("indexofoutput") == on_stop[0],
                                 folder + ": the root's onStop is linked into the diagram")

    def test_stop_robot_cancels_a_calibration_then_stops_and_never_raises(self):
        lib = load_box_lib()
        log = []
        lib.stop_robot(FakeSession({"HoloNav": FakeService(log, "HoloNav", fail=("cancelCalibration",))}),
                       calibrating=True)
        self.assertEqual([c[1] for c in log], ["cancelCalibration", "stop"])
        log[:] = []
        lib.stop_robot(FakeSession({"HoloNav": FakeService(log, "HoloNav", fail=("stop",))}))
        self.assertEqual([c[1] for c in log], ["stop"])
        lib.stop_robot(FakeSession({}))  # no service at all: nothing raised

    def test_the_tablet_url_is_the_robots_address_and_the_configured_port(self):
        lib = load_box_lib()
        log = []
        tablet = FakeService(log, "ALTabletService", {"robotIp": "198.18.0.1", "showWebview": True})
        with tempfile.TemporaryDirectory() as tmp:
            config = os.path.join(tmp, "holonav.json")
            with open(config, "w") as f:
                json.dump({"http": {"port": 8123}}, f)
            self.assertEqual(lib.page_url(FakeSession({"ALTabletService": tablet}), "calibration", config),
                             "http://198.18.0.1:8123/#calibration")
            tablet.answers["robotIp"] = "10.0.0.7"
            self.assertEqual(lib.page_url(FakeSession({"ALTabletService": tablet}), "navigation", config),
                             "http://10.0.0.7:8123/#navigation")
            with open(config, "w") as f:
                f.write("{not json")
            self.assertEqual(lib.http_port(config), 8080)
        # The package's own config names the port the page uses.
        with open(os.path.join(SOURCE, "module/service/holonav.robot.json")) as f:
            self.assertEqual(lib.http_port(os.path.join(SOURCE, "module/service/holonav.robot.json")),
                             json.load(f)["http"]["port"])
        # No address is written into the boxes.
        for folder, box, script in box_scripts():
            self.assertNotIn("198.18.0.1", script, folder)
        with open(os.path.join(SOURCE, "behaviors/lib/holonav_box.py")) as f:
            self.assertNotIn("198.18.0.1", f.read())

    def test_the_robot_speaks_every_message_in_english_and_japanese(self):
        lib = load_box_lib()
        spoken = set()
        for folder, box, script in box_scripts():
            spoken |= set(re.findall(r'say\(session, "(\w+)"', script))
        self.assertTrue(spoken)
        self.assertEqual(spoken - set(lib.MESSAGES), set(), "messages without a text")
        values = {"mm": 1.5, "reason": "x"}
        for key, (english, japanese) in lib.MESSAGES.items():
            self.assertTrue(english.strip() and japanese.strip(), key)
            self.assertNotEqual(english, japanese, key)
            self.assertTrue(re.search(u"[\u3040-\u30ff\u4e00-\u9fff]", japanese), key + " is not Japanese")
            # Both take the same values.
            self.assertEqual(re.findall(r"%\((\w+)\)", english), re.findall(r"%\((\w+)\)", japanese), key)
        log = []
        tts = FakeService(log, "ALTextToSpeech", {"getLanguage": "Japanese"})
        self.assertEqual(lib.text(FakeSession({"ALTextToSpeech": tts}), "arrived"), lib.MESSAGES["arrived"][1])
        tts.answers["getLanguage"] = "English"
        self.assertEqual(lib.text(FakeSession({"ALTextToSpeech": tts}), "stopped", reason="blocked"),
                         "I stopped: blocked")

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
                    info = pkg.getinfo(f.get("path"))
                    mode = info.external_attr >> 16
                    self.assertTrue(stat.S_ISREG(mode), "not recorded as a regular file: %o" % mode)
                    self.assertEqual(mode & 0o777, 0o755)
                    self.assertEqual(info.create_system, 3)  # Unix attributes
                self.assertIn("holonav.pml", names)  # next to manifest.xml
                pml = ET.fromstring(pkg.read("holonav.pml"))
                for d in pml.iter("BehaviorDescription"):
                    self.assertIn(d.get("src") + "/" + d.get("xar"), names)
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
