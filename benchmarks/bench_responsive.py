"""
Benchmark: does a slow plan hold up the planner's executor?  Pose gaps while planning.

Runs ``sim_puck`` and ``impulse_planner`` in this process on one SingleThreadedExecutor
(the sim publishes ``puck/pose`` at 50 Hz: a gap of 20 ms between pose callbacks is the
ideal) with the 12 × 4 cm box, whose plans take 0.1–1 s, and sends goals.  Every pose
callback of the planner (a second subscription of its own to ``puck/pose``) is timed; the
figure is the largest gap between two of them while goals were planned and struck, with
the plans made on the planner's own thread (the node as shipped) and, in the same run, made
in the step itself (each logic's ``planner`` None: the baseline, as before).

    python benchmarks/bench_responsive.py [--goals N]
"""
from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(60 + os.getpid() % 40))

from geometry_msgs.msg import Pose2D as Pose2DMsg  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from impulse_ros.nodes.client import GoalClient  # noqa: E402, I100
from impulse_ros.nodes.planner_node import PlannerNode  # noqa: E402
from impulse_ros.nodes.sim_puck_node import SimPuckNode  # noqa: E402

BOX = {'object.support': 'polygon', 'object.mass': 0.2, 'sim.time_scale': 4.0,
       'planner.learn': False}
GOALS = [(0.3, 0.1, 0.5), (0.0, 0.0, 0.0), (-0.2, 0.25, 1.0), (0.1, -0.2, -0.5),
         (0.35, 0.0, 2.0), (0.0, 0.0, 0.0)]


def run(threaded, goals):
    """Return (largest pose gap while planning [s], median gap [s], goals reached)."""
    params = [Parameter(k, value=v) for k, v in BOX.items()]
    planner, sim = PlannerNode(parameter_overrides=params), SimPuckNode(parameter_overrides=params)
    client = GoalClient()
    if not threaded:
        for logic in planner.goals.logics.values():
            logic.planner = None          # the baseline: plans made in the step
    seen = []
    # A second subscription of the planner's to the same topic, served by the same executor:
    # while the executor is held up, it is held up too.
    sub = planner.create_subscription(Pose2DMsg, 'puck/pose',
                                      lambda _: seen.append(time.perf_counter()), 10)
    ex = SingleThreadedExecutor()
    for n in (planner, sim, client):
        ex.add_node(n)
    try:
        end = time.monotonic() + 10
        while not client.connected and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.01)
        gaps, reached = [], 0
        for goal in goals:
            seen.clear()
            client.send(*goal)
            t_end = time.monotonic() + 60
            while client.outcome() is None and time.monotonic() < t_end:
                ex.spin_once(timeout_sec=0.005)
            out = client.outcome()
            reached += out is not None and out['state'] == 'succeeded'
            gaps += [b - a for a, b in zip(seen, seen[1:])]
        return max(gaps), statistics.median(gaps), reached
    finally:
        ex.shutdown()
        planner.destroy_subscription(sub)
        for n in (client, sim, planner):
            n.destroy_node()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--goals', type=int, default=len(GOALS))
    args = ap.parse_args(argv)
    goals = (GOALS * (args.goals // len(GOALS) + 1))[:args.goals]
    rclpy.init()
    try:
        inline = run(False, goals)
        threaded = run(True, goals)
    finally:
        rclpy.shutdown()
    for label, (worst, median, reached) in (('plans in the step (before)', inline),
                                            ('plans on the planner thread', threaded)):
        print(f'{label}: largest gap between pose callbacks {worst * 1e3:.0f} ms (median '
              f'{median * 1e3:.1f} ms; 20 ms at 50 Hz), {reached}/{len(goals)} goals reached')
    print(f'the largest gap, thread against step: {threaded[0] / inline[0]:.2f}×')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
