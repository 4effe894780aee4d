"""
Benchmark: does a slow plan, or learning, hold up the planner's executor?  Pose gaps.

Runs ``impulse_planner`` in this process on a SingleThreadedExecutor, beside a ``sim_puck``
process (the sim publishes ``puck/pose`` at 50 Hz: a gap of 20 ms between pose callbacks is the
ideal) with the 12 × 4 cm box, whose plans take 0.1–1 s and whose learning from a strike
0.2–0.8 s, and sends goals, with learning off and on.  Every pose callback of the planner (a
second subscription of its own to ``puck/pose``) is timed against the middleware's reception
of that pose: the figure is the longest a pose waited for the planner's executor while goals
were planned, struck and learnt from (and, for context, the largest gap between two
callbacks, which the sim's own pauses widen), with the node as
shipped (plans and lessons on the planner's own thread, the interpreter's switch interval
``planner_node.SWITCH_INTERVAL``) and, in the same run, two baselines: the same with
CPython's default 5 ms switch interval, and everything made in the step itself (each
logic's ``planner`` None).  The sim is a process of its own, as in use.

    python benchmarks/bench_responsive.py [--goals N]
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(60 + os.getpid() % 40))

from geometry_msgs.msg import Pose2D as Pose2DMsg  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from impulse_ros.demo import node_command  # noqa: E402, I100
from impulse_ros.nodes.client import GoalClient  # noqa: E402
from impulse_ros.nodes.planner_node import PlannerNode  # noqa: E402

BOX = {'object.support': 'polygon', 'object.mass': 0.2, 'sim.time_scale': 4.0}
GOALS = [(0.3, 0.1, 0.5), (0.0, 0.0, 0.0), (-0.2, 0.25, 1.0), (0.1, -0.2, -0.5),
         (0.35, 0.0, 2.0), (0.0, 0.0, 0.0)]


#: the node as shipped, and the baselines
SETUPS = (('as shipped', True, None), ('switch interval 5 ms', True, 0.005),
          ('all in the step', False, None))


def run(learn, threaded, switch, goals):
    """Return (longest wait of a pose [s], largest gap [s], median gap [s], goals reached)."""
    values = dict(BOX, **{'planner.learn': learn})
    sim = subprocess.Popen(
        node_command('sim_puck_node', 'impulse_ros.nodes.sim_puck_node')
        + ['--ros-args', '--log-level', 'warn', *(a for k, v in values.items()
                                                  for a in ('-p', f'{k}:={v}'))],
        stdin=subprocess.DEVNULL)
    planner = PlannerNode(parameter_overrides=[Parameter(k, value=v) for k, v in values.items()])
    client = GoalClient()
    shipped = sys.getswitchinterval()
    if switch is not None:
        sys.setswitchinterval(switch)
    if not threaded:
        for logic in planner.goals.logics.values():
            logic.planner = None          # the baseline: plans and lessons made in the step
    seen = []
    # A second subscription of the planner's to the same topic, served by the same executor:
    # while the executor is held up, it is held up too.
    sub = planner.create_subscription(
        Pose2DMsg, 'puck/pose',
        lambda _, info: seen.append((time.time_ns(), info['received_timestamp'])), 10)
    ex = SingleThreadedExecutor()
    for n in (planner, client):
        ex.add_node(n)
    try:
        end = time.monotonic() + 30
        while not client.connected and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.01)
        gaps, waits, reached = [], [], 0
        for goal in goals:
            seen.clear()
            client.send(*goal)
            t_end = time.monotonic() + 60
            while client.outcome() is None and time.monotonic() < t_end:
                ex.spin_once(timeout_sec=0.005)
            out = client.outcome()
            reached += out is not None and out['state'] == 'succeeded'
            gaps += [1e-9 * (b[0] - a[0]) for a, b in zip(seen, seen[1:])]
            waits += [1e-9 * (t - received) for t, received in seen]
        return max(waits), max(gaps), statistics.median(gaps), reached
    finally:
        sys.setswitchinterval(shipped)
        ex.shutdown()
        planner.destroy_subscription(sub)
        for n in (client, planner):
            n.destroy_node()
        sim.send_signal(subprocess.signal.SIGINT)
        sim.wait(timeout=10)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--goals', type=int, default=len(GOALS))
    args = ap.parse_args(argv)
    goals = (GOALS * (args.goals // len(GOALS) + 1))[:args.goals]
    rclpy.init()
    try:
        rows = [(learn, label, run(learn, threaded, switch, goals))
                for learn in (False, True) for label, threaded, switch in SETUPS]
    finally:
        rclpy.shutdown()
    for learn, label, (wait, worst, median, reached) in rows:
        print(f'learning {"on " if learn else "off"}, {label}: a pose waited at most '
              f'{wait * 1e3:.1f} ms; largest gap between pose callbacks {worst * 1e3:.0f} ms '
              f'(median {median * 1e3:.1f} ms; 20 ms at 50 Hz), {reached}/{len(goals)} goals '
              'reached')
    for learn in (False, True):
        worst = {label: gaps[0] for on, label, gaps in rows if on == learn}
        print(f'learning {"on " if learn else "off"}: the longest wait as shipped against all in '
              f'the step {worst["as shipped"] / worst["all in the step"]:.2f}×, against a 5 ms '
              f'switch interval {worst["as shipped"] / worst["switch interval 5 ms"]:.2f}×')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
