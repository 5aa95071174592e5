#!/usr/bin/env python3
"""`holonav --robot tcp://...` (the binary that runs on the robot, or beside it) against the
simulated Pepper behind fake NAOqi services over a real qi session (holonav-fake-naoqi), with
the simulated companion app pairing through the page's key as a person would:

  1. calibration (two-rotation) and a navigation leg down willow's corridor, driven through the
     web API; their errors against the fake's ground truth (--truth-file), with the in-process
     demo's targets: goal within 0.10 m and 5 degrees, no collision, the mount within 5 mm and
     10 mrad;
  2. NAOqi killed (SIGKILL): the service stops and reports "robot_unavailable"; NAOqi started
     again on the same port: the service reconnects, the app pairs again, goals are taken.

    remote_test.py BUILD_DIR WORK_DIR [--report F] [--package DIR]

With --package, the holonav under test is an unpacked package's bin/holonav (its map and web
page), for instance the robot's i686 build (module/tools/robot_build.sh), against this build's
fake NAOqi (x86-64): the same qi protocol between a 32-bit and a 64-bit libqi.
Exit status 0 when every check holds. Every wait is on a condition with a deadline.
"""

import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

BUILD, WORK = sys.argv[1], sys.argv[2]
REPORT = sys.argv[sys.argv.index("--report") + 1] if "--report" in sys.argv else None
PACKAGE = sys.argv[sys.argv.index("--package") + 1] if "--package" in sys.argv else None
HOLONAV = os.path.join(PACKAGE, "bin", "holonav") if PACKAGE else os.path.join(BUILD, "module", "holonav")
PACKAGE_ARGS = (["--map", os.path.join(PACKAGE, "maps", "floor.yaml"),
                 "--web-root", os.path.join(PACKAGE, "web")] if PACKAGE else [])
FAKE = os.path.join(BUILD, "module", "holonav-fake-naoqi")
START_POSE = (40.0, 45.0, -2.0)  # willow's long corridor (the demo's start)
GOAL = (36.5, 37.3, -2.0)  # ~9 m down the corridor


class Process:
    """A child whose stdout lines are collected on a thread."""

    def __init__(self, args, name):
        self.name = name
        self.lines = []
        self.lock = threading.Lock()
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, bufsize=1)
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            with self.lock:
                self.lines.append(line.rstrip("\n"))

    def wait_line(self, pattern, timeout):
        """The first match of `pattern` in a line (waiting for it), or fail."""
        regex = re.compile(pattern)
        end = time.time() + timeout
        while time.time() < end:
            with self.lock:
                for line in self.lines:
                    m = regex.search(line)
                    if m:
                        return m
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        fail("%s: no line matching %r; its output:\n%s" % (self.name, pattern, self.output()))

    def output(self):
        with self.lock:
            return "\n".join(self.lines[-60:])

    def stop(self, sig=signal.SIGTERM):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


children = []


def fail(message):
    for child in children:
        child.stop(signal.SIGKILL)
    print("FAIL: " + message)
    sys.exit(1)


def wait_for(what, predicate, timeout):
    end = time.time() + timeout
    last = None
    while time.time() < end:
        last = predicate()
        if last:
            return last
        time.sleep(0.2)
    fail("timed out after %.0f s waiting for %s" % (timeout, what))


def start_fake(listen, truth):
    fake = Process([FAKE, "--listen", listen, "--truth-file", truth, "--seed", "3",
                    "--pose", ",".join(str(v) for v in START_POSE)], "holonav-fake-naoqi")
    children.append(fake)
    url = fake.wait_line(r"NAOqi on (tcp://\S+)", 60).group(1)
    return fake, url


class Api:
    def __init__(self, port, key):
        self.base = "http://127.0.0.1:%d" % port
        self.key = key

    def call(self, method, path, body=None):
        data = json.dumps(body).encode() if body is not None else None
        request = urllib.request.Request(self.base + path, data=data, method=method)
        request.add_header("Authorization", "Bearer " + self.key)
        if data is not None:
            request.add_header("Content-Type", "application/json")
        try:
            with urllib.request.urlopen(request, timeout=30) as response:
                return response.status, json.loads(response.read() or b"null")
        except urllib.error.HTTPError as error:
            return error.code, json.loads(error.read() or b"null")

    def state(self):
        return self.call("GET", "/api/state")[1]


def read_truth(path):
    for _ in range(100):
        try:
            with open(path) as f:
                return json.load(f)
        except (OSError, ValueError):
            time.sleep(0.1)
    fail("no ground truth in " + path)


def quaternion_angle(a, b):
    dot = abs(sum(x * y for x, y in zip(a, b)))
    return 2.0 * math.acos(min(1.0, dot))


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    truth_file = os.path.join(WORK, "truth.json")
    state_dir = os.path.join(WORK, "state")
    fake, url = start_fake("tcp://127.0.0.1:0", truth_file)
    started = time.time()
    holonav = Process([HOLONAV, "--robot", url, "--state-dir", state_dir, "--port", "0",
                       "--http-port", "0", "--tablet-host", "127.0.0.1"] + PACKAGE_ARGS,
                      "holonav --robot")
    children.append(holonav)
    http_port = int(holonav.wait_line(r"web page on port (\d+)", 120).group(1))
    with open(os.path.join(state_dir, "holonav-operator-key")) as f:
        api = Api(http_port, f.read().strip())

    # The companion app pairs with the code the page gives for the key shown on the tablet.
    fake.wait_line(r"the companion app paired", 60)
    wait_for("the device to stream", lambda: api.state()["device"]["connected"], 60)
    print("paired and streaming %.1f s after start" % (time.time() - started))

    # 1. Calibration over the qi session.
    status, answer = api.call("POST", "/api/calibration", {"method": "two-rotation"})
    if status != 202:
        fail("calibration refused: %s %s" % (status, answer))
    t0 = time.time()
    wait_for("the calibration to end",
             lambda: api.state()["calibration"]["state"] != "running", 600)
    calibration_s = time.time() - t0
    with open(os.path.join(state_dir, "holonav-calibration.json")) as f:
        estimate = json.load(f)
    truth = read_truth(truth_file)
    est = estimate["head_T_device"]
    t_est = [est["position"][k] for k in "xyz"]
    q_est = [est["orientation"][k] for k in "wxyz"]
    t_true, q_true = truth["head_T_device"]["t"], truth["head_T_device"]["q"]
    calibration_mm = 1000.0 * math.dist(t_est, t_true)
    calibration_mrad = 1000.0 * quaternion_angle(q_est, q_true)
    print("calibration: %.2f mm, %.2f mrad off the true mount (%.0f s)"
          % (calibration_mm, calibration_mrad, calibration_s))

    # 2. Align from a guess near the truth, then one leg down the corridor.
    truth = read_truth(truth_file)
    x, y, yaw = truth["map_T_foot"]
    status, answer = api.call("POST", "/api/alignment",
                              {"x": x + 0.3, "y": y - 0.25, "yaw": yaw + math.radians(6.0)})
    if status != 200:
        fail("alignment refused: %s %s" % (status, answer))
    wait_for("localization ok", lambda: api.state()["localization"]["state"] == "ok", 60)
    status, answer = api.call("POST", "/api/goal", {"x": GOAL[0], "y": GOAL[1], "yaw": GOAL[2]})
    if status not in (200, 202):
        fail("goal refused: %s %s" % (status, answer))
    t0 = time.time()
    wait_for("the navigation to end", lambda: api.state()["navigation"]["state"] == "idle", 300)
    navigation_s = time.time() - t0
    result = api.state()["navigation"]["last_result"]
    truth = read_truth(truth_file)
    gx, gy, gyaw = truth["map_T_foot"]
    goal_m = math.hypot(gx - GOAL[0], gy - GOAL[1])
    goal_deg = abs(math.degrees(math.atan2(math.sin(gyaw - GOAL[2]), math.cos(gyaw - GOAL[2]))))
    print("navigation: %s; %.3f m, %.2f deg from the goal, %d collisions (%.0f s)"
          % (result, goal_m, goal_deg, truth["collisions"], navigation_s))

    # 3. NAOqi dies: the service stops the robot and says so.
    fake.stop(signal.SIGKILL)
    t0 = time.time()
    down = wait_for("robot_unavailable, for NAOqi's sake",
                    lambda: (lambda s: s if s["state"] == "robot_unavailable" and
                             "NAOqi" in s["reason"] else None)(api.state()), 60)
    lost_s = time.time() - t0
    print("NAOqi killed: \"%s\" after %.2f s (%s)" % (down["state"], lost_s, down["reason"]))
    status, answer = api.call("POST", "/api/goal", {"x": GOAL[0], "y": GOAL[1]})
    refused_while_down = status not in (200, 202)
    # NAOqi again on the same port: the service reconnects, the tablet shows the page, the app
    # pairs again.
    fake2, _ = start_fake(url, truth_file)
    t0 = time.time()
    holonav.wait_line(r"connected to NAOqi again", 60)
    fake2.wait_line(r"the companion app paired", 60)
    wait_for("the service back",
             lambda: api.state()["state"] not in ("robot_unavailable",), 60)
    back_s = time.time() - t0
    print("NAOqi back: reconnected and paired in %.2f s; state %s" % (back_s, api.state()["state"]))

    report = {"calibration_error_mm": calibration_mm, "calibration_error_mrad": calibration_mrad,
              "calibration_s": calibration_s, "navigation_result": result,
              "goal_error_m": goal_m, "goal_error_deg": goal_deg,
              "collisions": truth["collisions"], "navigation_s": navigation_s,
              "robot_unavailable_after_s": lost_s, "reconnected_after_s": back_s}
    if REPORT:
        with open(REPORT, "w") as f:
            json.dump(report, f, indent=2)
    holonav.stop()
    fake2.stop()
    checks = [
        (result == "goal reached", "the goal was reached (%s)" % result),
        (goal_m <= 0.10 and goal_deg <= 5.0, "goal within 0.10 m and 5 deg"),
        (truth["collisions"] == 0, "no collision"),
        (calibration_mm <= 5.0 and calibration_mrad <= 10.0, "mount within 5 mm and 10 mrad"),
        ("NAOqi" in down["reason"], "the reason names NAOqi"),
        (refused_while_down, "goals refused while NAOqi is away"),
        (holonav.proc.returncode == 0, "holonav --robot exits 0 on SIGTERM"),
    ]
    failed = [what for ok, what in checks if not ok]
    if failed:
        fail("; ".join(failed) + "\n" + holonav.output())
    print("OK: " + json.dumps(report))


if __name__ == "__main__":
    main()
