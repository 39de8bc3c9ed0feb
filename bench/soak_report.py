#!/usr/bin/env python3
"""Soak report (bench/soak.sh): per phase (monitor CSV + nav_benchmark JSON), the manager's RSS
and per-scan time (Slam registration, and the manager's CPU per scan) over the first and the last
simulated hour, goals reached, collisions, aborts by reason, exceptions. Markdown on stdout.

Usage: soak_report.py NAME=PREFIX ...   (PREFIX.csv from soak_monitor.py, PREFIX.json from
nav_benchmark)"""
import collections
import csv
import json
import re
import sys


def window(rows, lo, hi):
    return [r for r in rows if lo - 0.5 <= r["sim_s"] <= hi + 0.5]  # float sums of the stamps


def hour_stats(rows):
    """RSS at the window's end, Slam ms per scan (mean), manager CPU ms per scan."""
    if len(rows) < 2:
        return None
    scans = sum(r["scans"] for r in rows[1:])
    ms = sum(r["scans"] * r["scan_ms_mean"] for r in rows[1:]) / scans if scans else 0.0
    cpu = (rows[-1]["cpu_s"] - rows[0]["cpu_s"]) * 1000.0 / scans if scans else 0.0
    return {"rss_mb": rows[-1]["rss_kb"] / 1024.0, "slam_ms": ms, "cpu_ms": cpu, "scans": scans,
            "traj": rows[-1]["trajectory_kept"], "points": rows[-1]["map_points"]}


def main():
    print("| phase | sim h | window min | RTF | goals reached | collisions | people contacts (robot) | "
          "aborts by reason | exceptions | RSS MB end of 1st h -> end | growth after 1st h | "
          "Slam ms/scan 1st h -> last h | manager CPU ms/scan 1st h -> last h | trajectory "
          "kept | map points |")
    print("|" + "---|" * 15)
    for arg in sys.argv[1:]:
        name, prefix = arg.split("=", 1)
        with open(prefix + ".csv") as f:
            rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
        rows = [r for r in rows if r["sim_s"] > 0]
        try:
            with open(prefix + ".json") as f:
                nav = json.load(f)
        except (OSError, ValueError):
            nav = None
        if not rows:
            print("| %s | no samples |" % name + " |" * 13)
            continue
        t0, t1 = rows[0]["sim_s"], rows[-1]["sim_s"]
        # The first and the last hour; a phase shorter than 3 h compares its first and last
        # third instead (the window is in the table).
        win = min(3600.0, (t1 - t0) / 3.0)
        first = hour_stats(window(rows, t0, t0 + win))
        last = hour_stats(window(rows, t1 - win, t1))
        wall = rows[-1]["wall_s"] - rows[0]["wall_s"]
        rtf = (t1 - t0) / wall if wall > 0 else 0.0
        aborts = collections.Counter()
        reached = goals = coll = people = 0
        if nav:
            goals, reached, coll = nav["goals"], nav["reached"], nav["collisions"]
            people = nav.get("people_contacts_robot_fault", 0)
            for g in nav["goals_detail"]:
                if not g["reached"]:
                    if g["state"] == "SUCCEEDED":  # the Controller's estimate was within tolerance
                        aborts["SUCCEEDED but off the goal by the ground truth"] += 1
                        continue
                    text = g["text"].split(":")[0][:60] if g["text"] else "(no text)"
                    aborts["%s: %s" % (g["state"], text)] += 1
        # "no plan" aborts: the Planner's reasons, from the phase's log.
        planner = collections.Counter()
        try:
            with open(prefix + ".log", errors="replace") as f:
                for line in f:
                    m = re.search(r"make_plan failed \(\d+ failures\): ([a-z_ ]+):", line)
                    if m:
                        planner[m.group(1)] += 1
        except OSError:
            pass
        abort_text = "; ".join("%s x%d" % kv for kv in aborts.most_common()) or "none"
        if planner:
            abort_text += " (make_plan failures: %s)" % ", ".join(
                "%s x%d" % kv for kv in planner.most_common())
        growth = 100.0 * (last["rss_mb"] - first["rss_mb"]) / first["rss_mb"]
        if not first or not last:
            print("| %s | %.2f | too few samples |" % (name, (t1 - t0) / 3600.0) + " |" * 12)
            continue
        print("| %s | %.2f | %.0f | %.1f | %d/%d (%.1f %%) | %d | %d | %s | %d | %.1f -> %.1f | %+.1f %% "
              "| %.2f -> %.2f | %.2f -> %.2f | %d | %d |" % (
                  name, (t1 - t0) / 3600.0, win / 60.0, rtf, reached, goals,
                  100.0 * reached / goals if goals else 0.0, coll, people, abort_text,
                  int(rows[-1]["exceptions"]), first["rss_mb"], last["rss_mb"], growth,
                  first["slam_ms"], last["slam_ms"], first["cpu_ms"], last["cpu_ms"],
                  last["traj"], last["points"]))


if __name__ == "__main__":
    main()
