#!/usr/bin/env python3
"""holonav-demo with and without obstacles, seed by seed: the table docs/benchmarks.md quotes.

  tests/bench/demo_obstacles.py BUILD_DIR [--seeds 1-20] [--obstacles 4] [--speed 10]

For each seed: `holonav-demo --seed S` (no obstacles) and `holonav-demo --obstacles N --seed S`,
one after the other (each uses both cores' worth of threads). Prints a Markdown table: the
outcome of each, the navigation time (robot seconds from the first goal to the end; the same
calibration and alignment come before it in both runs) and its ratio, the goal error, each
run's largest localization error (the localized foot against the truth), how far each drove
(the true foot's path, sampled every half robot second), how long the run with obstacles
waited and why (the page's reason at each sample: the way closed, a longer way round being
waited for, giving way, looking into the lasers' gaps, backing away from someone at the robot),
and a summary against issue 17's targets (every run reaches the room or ends blocked, 0
collisions, goal within 0.10 m / 5 deg, navigation time <= 1.5x the obstacle-free run's).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def seeds_of(text):
    out = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            out.extend(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


def run(demo, seed, obstacles, speed, workdir):
    report = os.path.join(workdir, f"seed{seed}-obs{obstacles}.json")
    state = os.path.join(workdir, f"state-{seed}-{obstacles}")
    cmd = [demo, "--seed", str(seed), "--speed", str(speed), "--report", report,
           "--state-dir", state]
    if obstacles:
        cmd += ["--obstacles", str(obstacles)]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if not os.path.exists(report):
        return {"failure": f"no report (exit {proc.returncode}): {proc.stderr.strip()[-200:]}"}
    with open(report) as f:
        return json.load(f)


def outcome(r):
    if r.get("collisions"):
        return "collision"
    if r.get("reached"):
        return "reached"
    failure = r.get("failure") or ""
    if "blocked" in failure:
        return "blocked"
    if "did not finish" in failure:
        return "not finished"
    return "failed"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("build")
    p.add_argument("--seeds", default="1-20")
    p.add_argument("--obstacles", type=int, default=4)
    p.add_argument("--speed", type=float, default=10.0)
    a = p.parse_args()
    demo = os.path.join(a.build, "module", "holonav-demo")
    if not os.access(demo, os.X_OK):
        sys.exit(f"demo_obstacles.py: {demo} is not built")
    rows, ratios, counts, loc_max = [], [], {}, []
    with tempfile.TemporaryDirectory() as workdir:
        for seed in seeds_of(a.seeds):
            free = run(demo, seed, 0, a.speed, workdir)
            obs = run(demo, seed, a.obstacles, a.speed, workdir)
            kind = outcome(obs)
            counts[kind] = counts.get(kind, 0) + 1
            ratio = None
            if free.get("reached") and obs.get("reached") and free.get("navigation_s"):
                ratio = obs["navigation_s"] / free["navigation_s"]
                ratios.append(ratio)

            def cell(r):
                t = r.get("navigation_s")
                text = outcome(r) + (f", {t:.0f} s" if t is not None else "")
                if not r.get("reached") and r.get("failure"):
                    text += f" ({r['failure'][:90]})"
                if r.get("collision_at"):
                    x, y, _, t = r["collision_at"]
                    text += f" [touched at ({x:.2f}, {y:.2f}), robot time {t:.0f} s"
                    c = r.get("collision") or {}
                    if c.get("velocity"):
                        vx, vy, wz = c["velocity"]
                        text += (f", moving ({vx:.2f}, {vy:.2f}) m/s, {wz:.2f} rad/s, "
                                 f"{c.get('nearest')} nearest at {c.get('nearest_m', 0):.2f} m")
                    text += "]"
                return text

            err = (f"{obs['goal_error_m']:.3f} m / {obs['goal_error_deg']:.1f} deg"
                   if obs.get("reached") else "-")
            rows.append(f"| {seed} | {cell(free)} | {cell(obs)} | "
                        f"{ratio:.2f} |" if ratio is not None else
                        f"| {seed} | {cell(free)} | {cell(obs)} | - |")
            rows[-1] += f" {err} | {obs.get('nearest_obstacle_m') or 0:.2f} m |"
            loc = [r.get("localization_error_max_m") for r in (free, obs)]
            rows[-1] += " " + " / ".join(f"{e:.3f}" if e is not None else "-" for e in loc) + " m |"
            driven = [r.get("driven_m") for r in (free, obs)]
            rows[-1] += " " + " / ".join(f"{d:.0f}" if d is not None else "-" for d in driven) + " m |"
            waited = obs.get("waited_s") or {}
            rows[-1] += " " + (", ".join(f"{k} {v:.0f}" for k, v in sorted(
                waited.items(), key=lambda kv: -kv[1]) if v >= 0.5) or "-") + " |"
            for e in loc:
                if e is not None:
                    loc_max.append(e)
            print(rows[-1], file=sys.stderr, flush=True)
    print(f"holonav-demo --obstacles {a.obstacles}, seeds {a.seeds}, speed {a.speed:g}: "
          "navigation time (robot s, first goal to end)\n")
    print("| seed | without obstacles | with them | time ratio | goal error | nearest obstacle "
          "| localization error, max (without / with) | driven (without / with) "
          "| waited, by why (robot s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    n = sum(counts.values())
    print()
    print(f"{n} runs: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items())))
    if ratios:
        print(f"time ratio over the {len(ratios)} reached: median {statistics.median(ratios):.2f}, "
              f"max {max(ratios):.2f}, {sum(r > 1.5 for r in ratios)} above 1.5")
    if loc_max:
        print(f"localization error, each run's max: median {statistics.median(loc_max):.3f} m, "
              f"max {max(loc_max):.3f} m, {sum(e > 0.10 for e in loc_max)} of {len(loc_max)} "
              "runs above the demo's 0.10 m")


if __name__ == "__main__":
    main()
