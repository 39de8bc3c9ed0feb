#!/usr/bin/env python3
"""Soak monitor (bench/soak.sh): samples the nodelet manager's RSS and CPU time, the Slam's
~stats (scans, registration time, trajectory kept, map points, sim time) and every node's
~callback_exceptions, one CSV row every --period wall seconds, until killed.

A rospy node without its own /clock subscription (disable_rostime: at 20x the Simulator's
/clock is 2,000 messages a second, which would cost this monitor more CPU than it measures);
sim time comes with the Slam's ~stats."""
import argparse
import os
import signal
import sys
import threading
import time
import xmlrpc.client

import rosgraph
import rospy
from std_msgs.msg import Float64MultiArray, UInt64

NODES = ["laser_bridge", "slam", "planner", "controller", "simulator"]


def manager_pid(name):
    master = rosgraph.Master("/soak_monitor")
    uri = master.lookupNode(name)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/soak_monitor")
    return pid if code == 1 else None


def proc_sample(pid):
    with open("/proc/%d/status" % pid) as f:
        rss = next(int(l.split()[1]) for l in f if l.startswith("VmRSS:"))
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    ticks = os.sysconf("SC_CLK_TCK")
    return rss, (int(fields[11]) + int(fields[12])) / ticks  # utime + stime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--period", type=float, default=10.0)
    ap.add_argument("--manager", default="/sparse_nav_manager")
    args = ap.parse_args(rospy.myargv()[1:])
    rospy.init_node("soak_monitor", disable_rostime=True, disable_signals=True)
    lock = threading.Lock()
    acc = {"scans": 0, "ms_sum": 0.0, "ms_max": 0.0, "traj": 0, "points": 0, "sim": 0.0}
    exceptions = {}

    def on_stats(m):
        if len(m.data) < 6:
            return
        with lock:
            acc["scans"] += int(m.data[0])
            acc["ms_sum"] += m.data[0] * m.data[1]
            acc["ms_max"] = max(acc["ms_max"], m.data[2])
            acc["traj"], acc["points"], acc["sim"] = int(m.data[3]), int(m.data[4]), m.data[5]

    def on_exc(node):
        def cb(m):
            with lock:
                exceptions[node] = m.data
        return cb

    subs = [rospy.Subscriber("/slam/stats", Float64MultiArray, on_stats, queue_size=10)]
    subs += [rospy.Subscriber("/%s/callback_exceptions" % n, UInt64, on_exc(n), queue_size=1)
             for n in NODES]
    pid = None
    for _ in range(600):
        try:
            pid = manager_pid(args.manager)
            if pid:
                break
        except Exception:
            pass
        time.sleep(0.5)
    if not pid:
        sys.exit("soak_monitor: no %s" % args.manager)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    wall0 = time.time()
    with open(args.out, "w") as out:
        out.write("wall_s,sim_s,rss_kb,cpu_s,scans,scan_ms_mean,scan_ms_max,trajectory_kept,"
                  "map_points,exceptions\n")
        while not stop.is_set():
            stop.wait(args.period)
            try:
                rss, cpu = proc_sample(pid)
            except (OSError, StopIteration):
                break  # the manager is gone: the run is over
            with lock:
                row = (time.time() - wall0, acc["sim"], rss, cpu, acc["scans"],
                       acc["ms_sum"] / acc["scans"] if acc["scans"] else 0.0, acc["ms_max"],
                       acc["traj"], acc["points"], sum(exceptions.values()))
                acc.update(scans=0, ms_sum=0.0, ms_max=0.0)
            out.write("%.1f,%.2f,%d,%.2f,%d,%.3f,%.3f,%d,%d,%d\n" % row)
            out.flush()


if __name__ == "__main__":
    main()
