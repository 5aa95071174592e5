# -*- coding: utf-8 -*-
"""What the HoloNav behaviors' Python boxes share (NAOqi 2.5 runs Python 2.7; this also
compiles under Python 3: tests/package checks both). Each box puts this folder on sys.path and
calls these helpers with its session. The service is "HoloNav" (module/service/methods.h lists
its methods)."""

import json
import os
import sys
import time

# The package's config (holonav.json at the package's root, two folders up from here).
CONFIG_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "holonav.json")
DEFAULT_HTTP_PORT = 8080

# What the robot says, in the languages the package supports (manifest.xml).
MESSAGES = {
    "calibrate_head": (
        u"I will turn and nod my head to calibrate the HoloLens. Please keep clear.",
        u"ホロレンズのキャリブレーションのため、頭を回してうなずきます。離れてください。"),
    "calibrate_base": (
        u"I will spin twice and drive forward one metre to calibrate the HoloLens. "
        u"Please keep clear.",
        u"ホロレンズのキャリブレーションのため、二回まわって一メートル進みます。離れてください。"),
    "calibrated": (
        u"Calibrated, translation within %(mm).1f millimetres.",
        u"キャリブレーションしました。誤差は%(mm).1fミリ以内です。"),
    "calibration_failed": (
        u"Calibration failed: %(reason)s",
        u"キャリブレーションに失敗しました。%(reason)s"),
    "cannot_go": (u"I cannot go there.", u"そこへは行けません。"),
    "on_my_way": (u"On my way.", u"出発します。"),
    "pick_goal": (u"Pick a goal on my tablet.", u"タブレットで行き先を選んでください。"),
    "arrived": (u"I have arrived.", u"着きました。"),
    "stopped": (u"I stopped: %(reason)s", u"止まりました。%(reason)s"),
}


def http_port(config_path=CONFIG_PATH):
    """The web page's port from the package's config (its "http": {"port"}), else 8080."""
    try:
        with open(config_path) as f:
            port = int(json.load(f).get("http", {}).get("port", DEFAULT_HTTP_PORT))
        return port if 0 < port < 65536 else DEFAULT_HTTP_PORT
    except (IOError, OSError, ValueError, AttributeError, TypeError):
        return DEFAULT_HTTP_PORT


def page_url(session, section, config_path=CONFIG_PATH):
    """The page as the tablet reaches it: the robot's address on the tablet's link
    (ALTabletService.robotIp()) and the configured port, at a section."""
    ip = session.service("ALTabletService").robotIp()
    return "http://%s:%d/#%s" % (ip, http_port(config_path), section)


def show_page(session, section):
    """Shows the HoloNav web page on the tablet, at a section ("calibration", "navigation")."""
    try:
        session.service("ALTabletService").showWebview(page_url(session, section))
    except Exception:
        pass  # no tablet (a NAO, or the tablet is off): the voice still reports


def text(session, key, **values):
    """The message `key` in the robot's current language (Japanese or English)."""
    english, japanese = MESSAGES[key]
    try:
        language = session.service("ALTextToSpeech").getLanguage()
    except Exception:
        language = "English"
    message = japanese if language == "Japanese" else english
    return message % values if values else message


def say(session, key, **values):
    message = text(session, key, **values)
    if sys.version_info[0] < 3:
        message = message.encode("utf-8")  # NAOqi 2.5's Python 2 API takes UTF-8 bytes
    try:
        session.service("ALTextToSpeech").say(message)
    except Exception:
        pass


def stop_robot(session, calibrating=False):
    """What stopping a behavior does (onUnload, onInput_onStop): a running calibration is
    cancelled, then the robot stops. Never raises (the service may be gone already)."""
    try:
        holonav = session.service("HoloNav")
    except Exception:
        return
    if calibrating:
        try:
            holonav.cancelCalibration()
        except Exception:
            pass  # none was running
    try:
        holonav.stop()
    except Exception:
        pass


def run_calibration(session, method, logger, should_stop):
    """Starts a calibration and waits for its end; returns (ok, values) with values the
    "calibrated" message's {"mm": ...} or the "calibration_failed" message's {"reason": ...}.

    Progress goes to the log and (through the service) to the tablet's page.
    should_stop() is polled: when it becomes true the calibration is cancelled.
    """
    holonav = session.service("HoloNav")
    memory = session.service("ALMemory")
    progress = memory.subscriber("HoloNav/CalibrationProgress")

    def on_progress(value):
        try:
            logger.info("calibration %d %%: %s" % (int(100 * value["fraction"]), value["step"]))
        except Exception:
            pass

    link = progress.signal.connect(on_progress)
    try:
        try:
            holonav.calibrate(method)
        except Exception as error:  # a wrong state: the service says why
            return False, {"reason": str(error)}
        while True:
            state = json.loads(holonav.getCalibration())
            if state["state"] != "running":
                break
            if should_stop():
                holonav.cancelCalibration()
            time.sleep(0.5)
        if state["last_error"]:
            return False, {"reason": state["last_error"]}
        t = state["result"]["stddev_translation_m"]
        worst = max(abs(v) for v in t if v is not None) if t else 0.0
        return True, {"mm": 1000.0 * worst}
    finally:
        progress.signal.disconnect(link)
