"""Where the paced ROS 1 CPG node's iteration goes, part by part.

A benchmark, not a test. Starts the simulator node and the input driver (`astrocpg ros sim`,
`astrocpg ros drive`) on the ROS master at ROS_MASTER_URI, runs the CPG node in this
process, paced at 100 Hz, and times each part of every tick: the controller's tick with
the input rules (`CpgCore.step`), the joint command bundle's write, and the other 14
messages (12 per-joint commands, the counts, the applied rate). It alternates two ways of
publishing, ``--seconds`` each, ``--repeats`` times: ``in-tick`` (all 15 messages inside the
timed iteration, as the node did before) and ``after`` (the node's way: the iteration ends
with the bundle, the 14 follow once its clock has stopped). Prints each part's p50 and p99
per way, the iteration's, and the ratios, with the CPU model and the load average.

    bash scripts/with_roscore.sh .venv/bin/python benchmarks/ros_tick.py
    bash scripts/with_roscore.sh .venv/bin/python benchmarks/ros_tick.py --seconds 15 --repeats 3
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np

from machine import cpu_model  # benchmarks/machine.py


def main(argv: list[str] | None = None) -> int:
    from astrocpg.checks import check_duration
    from astrocpg.commandline import Parser, checked, count, parse_script

    # the commands' argument types: a bad value is one line naming the flag, exit status 2,
    # before the nodes start (and no master: one line, as the commands say it)
    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=checked(float, check_duration, param="seconds"), default=15.0,
                    help="paced seconds per way and repeat (default: 15)")
    ap.add_argument("--repeats", type=count("repeats", 1000), default=2, help="default: 2")
    a = parse_script(ap, argv)
    from astrocpg.ros.master import master_up, master_uri

    uri = master_uri()
    if not master_up(uri):
        ap.exit(2, f"{ap.prog}: error: no ROS master answers at {uri}: start one (`roscore`, Debian's ros-core), "
                   "or run this under scripts/with_roscore.sh, which starts its own\n")

    from astrocpg.ros.cpg_node import CpgNode

    exe = [sys.executable, "-m", "astrocpg", "ros"]
    null = subprocess.DEVNULL
    sim = subprocess.Popen(exe + ["sim", "--mode", "paced", "--duration", "0"], stdout=null, stderr=null)
    parts: dict[str, dict[str, list[float]]] = {w: {"step": [], "bundle": [], "others": [], "iteration": []}
                                                for w in ("in-tick", "after")}
    loads = [os.getloadavg()[0]]
    try:
        node = CpgNode(duration_s=0.0, initial_rate=30.0)
        drv = subprocess.Popen(exe + ["drive", "--schedule", "walk", "--duration", "0"], stdout=null, stderr=null)
        try:
            node.before_paced()
            for _ in range(a.repeats):
                for way in ("in-tick", "after"):
                    _run(node, way, a.seconds, parts[way])
                    loads.append(os.getloadavg()[0])
        finally:
            drv.send_signal(2)
            drv.wait(10)
            node.request_stop("done")
            node.shutdown()
    finally:
        sim.send_signal(2)
        sim.wait(10)

    print(f"ROS 1 CPG node, paced, {cpu_model()}, {os.cpu_count()} cores, load average {min(loads):.1f}-"
          f"{max(loads):.1f}; {a.repeats} x {a.seconds:g} s per way")
    print(f"{'part':10s} {'way':8s} {'p50 us':>8s} {'p99 us':>8s}")
    for p in ("step", "bundle", "others", "iteration"):
        for w in ("in-tick", "after"):
            v = np.asarray(parts[w][p]) * 1e6
            print(f"{p:10s} {w:8s} {np.percentile(v, 50):8.1f} {np.percentile(v, 99):8.1f}")
    it = {w: np.asarray(parts[w]["iteration"]) for w in parts}
    for q in (50, 99):
        r = np.percentile(it["after"], q) / np.percentile(it["in-tick"], q)
        print(f"iteration p{q}: after / in-tick = {r:.2f}")
    return 0


def _run(node, way: str, seconds: float, out: dict[str, list[float]]) -> None:
    """`seconds` of paced ticks, timed part by part, published `way`."""
    from astrocpg.ros.timing import PacedClock

    o, pc, now = node.outputs, time.perf_counter, node.rospy.Time.now
    clock = PacedClock()
    clock.start()
    k0 = node.core.ticks_done
    for k in range(k0, k0 + int(round(seconds * 100))):
        if not clock.wait_next(node.stop):
            return
        t0 = clock.begin()
        r = node.core.step(k)
        t1 = pc()
        if way == "in-tick":
            o.secondary(r)
        t2 = pc()
        b = o._bundle
        b.header.stamp = now()
        b.position = r.targets
        o.pub_bundle.publish(b)
        t3 = pc()
        clock.end(t0)
        if way == "after":
            o.secondary(r)
        t4 = pc()
        out["step"].append(t1 - t0)
        out["others"].append((t2 - t1) if way == "in-tick" else (t4 - t3))
        out["bundle"].append(t3 - t2)
        out["iteration"].append(t3 - t0)


if __name__ == "__main__":
    raise SystemExit(main())
