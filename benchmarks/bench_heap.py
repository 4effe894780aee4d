"""
Benchmark: what a full collection of the cyclic garbage collector costs a running node.

Builds ``impulse_planner`` (the ring puck as shipped, then the 12 × 4 cm box) and ``sim_puck``
in this process, as their executables do, and times ``gc.collect()`` over what start-up made
(the imports and the node's tables): CPython runs such a collection now and then, holding the
interpreter, so the executor, its poses and its goals wait that long.  Then the same after
``gc.freeze()``, which :func:`impulse_ros.nodes.msgs.run` calls before it spins.  Median of
five collections each.
    python benchmarks/bench_heap.py
"""
from __future__ import annotations

import gc
import os
import statistics
import time

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(60 + os.getpid() % 40))

import rclpy  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from impulse_ros.nodes.planner_node import PlannerNode  # noqa: E402, I100
from impulse_ros.nodes.sim_puck_node import SimPuckNode  # noqa: E402

BOX = {'object.support': 'polygon', 'object.mass': 0.2}


def full_collection_ms(repeat=5):
    """Median [ms] of ``repeat`` full collections."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        gc.collect()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def main():
    rclpy.init()
    try:
        for label, make in (('impulse_planner, ring puck', lambda: PlannerNode()),
                            ('impulse_planner, box', lambda: PlannerNode(parameter_overrides=[
                                Parameter(k, value=v) for k, v in BOX.items()])),
                            ('sim_puck, ring puck', lambda: SimPuckNode())):
            node = make()
            time.sleep(2.0)             # the planner prepares its models on a thread
            objects, before = len(gc.get_objects()), full_collection_ms()
            gc.freeze()
            after = full_collection_ms()
            gc.unfreeze()
            node.destroy_node()
            print(f"{label}: a full collection over this process's {objects} objects holds "
                  f'the interpreter {before:.1f} ms; after gc.freeze {after:.2f} ms')
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
