# -*- coding: utf-8 -*-
"""What the HoloNav behaviors' Python boxes share (NAOqi 2.5 runs Python 2.7; this also
compiles under Python 3). Each box puts this folder on sys.path and calls these helpers with
its session. The service is "HoloNav" (module/service/methods.h lists its methods)."""

import json
import time

TABLET_URL = "http://198.18.0.1:8080/"  # the robot as Pepper's tablet sees it


def show_page(session, section):
    """Shows the HoloNav web page on the tablet, at a section ("calibration", "navigation")."""
    try:
        session.service("ALTabletService").showWebview(TABLET_URL + "#" + section)
    except Exception:
        pass  # no tablet (a NAO, or the tablet is off): the voice still reports


def say(session, text):
    try:
        session.service("ALTextToSpeech").say(text)
    except Exception:
        pass


def run_calibration(session, method, logger, should_stop):
    """Starts a calibration and waits for its end; returns (ok, message).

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
            return False, str(error)
        while True:
            state = json.loads(holonav.getCalibration())
            if state["state"] != "running":
                break
            if should_stop():
                holonav.cancelCalibration()
            time.sleep(0.5)
        if state["last_error"]:
            return False, state["last_error"]
        t = state["result"]["stddev_translation_m"]
        worst = max(abs(v) for v in t if v is not None) if t else 0.0
        return True, "calibrated, translation within %.1f millimetres" % (1000.0 * worst)
    finally:
        progress.signal.disconnect(link)
