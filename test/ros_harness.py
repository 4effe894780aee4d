"""Both nodes plus a goal client on one SingleThreadedExecutor (launch-free)."""

import math
import time

from geometry_msgs.msg import TwistStamped
from impulse_ros.nodes.client import GoalClient
from impulse_ros.nodes.planner_node import PlannerNode
from impulse_ros.nodes.sim_puck_node import SimPuckNode
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

FAST = {'sim.time_scale': 25.0, 'sim.rate': 200.0, 'sim.publish_rate': 100.0}


def overrides(values):
    return [Parameter(k, value=v) for k, v in values.items()]


class Loop:
    """Planner, sim and goal client; ``params`` go to both nodes, ``sim_params`` to the sim."""

    def __init__(self, with_sim=True, sim_params=None, **params):
        values = dict(FAST, **params)
        self._sim_values = dict(values, **(sim_params or {}))
        self.executor = SingleThreadedExecutor()
        self.planner = PlannerNode(parameter_overrides=overrides(values))
        self.sim = None
        self.client = GoalClient(neighbours=values.get('neighbours.names', ()))
        self.commands = []
        self.client.create_subscription(TwistStamped, 'striker/cmd_vel', self.commands.append, 10)
        for n in (self.planner, self.client):
            self.executor.add_node(n)
        self._values = values
        if with_sim:
            self.add_sim()

    def add_sim(self):
        self.sim = SimPuckNode(parameter_overrides=overrides(self._sim_values))
        self.executor.add_node(self.sim)

    def spin_for(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def spin_until(self, predicate, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.01)
        return predicate()

    def wait_connected(self):
        assert self.spin_until(lambda: self.client.connected, 10.0), 'nodes did not connect'

    def goal(self, x, y, theta, timeout=30.0, subject='puck'):
        self.client.send(x, y, theta, subject)
        assert self.spin_until(lambda: self.client.outcome() is not None, timeout), (
            f'no outcome for goal {(x, y, theta)}: {self.client.history()[-1:]}'
        )
        return self.client.outcome()

    def max_command_speed(self):
        return max(
            (math.hypot(c.twist.linear.x, c.twist.linear.y) for c in self.commands), default=0.0
        )

    def close(self):
        self.executor.shutdown()
        for n in (self.sim, self.planner, self.client):
            if n is not None:
                n.destroy_node()
