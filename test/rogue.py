"""
A rogue operator for the adversarial node tests: raw striker commands and hostile parameters.

:class:`Rig` runs a sim_puck and/or an impulse_planner node in this process
with a goal client, all on one SingleThreadedExecutor driven by spin_once.
It publishes strike halves straight to the sim (any stamp, frame, pose or
speed), teleports the puck, records what the sim reports and sets
parameters through the nodes' parameter services (AsyncParameterClient),
always waiting for the reply with a timeout.
"""

import math
import time

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import PoseStamped, TwistStamped
from impulse_ros.nodes.client import GoalClient
from impulse_ros.nodes.planner_node import PlannerNode
from impulse_ros.nodes.sim_puck_node import SimPuckNode
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter as ParameterMsg
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient

FAST = {'sim.time_scale': 25.0, 'sim.rate': 200.0, 'sim.publish_rate': 100.0}
COMMANDS = 'sim_puck: commands'
LAST = ('last_refusal', 'last_refused_stamp')   #: the status values that are not counts
NS = 10 ** 9
GET_RESEND = 2.0   #: [s] between repeats of an unanswered get_parameters


def overrides(values):
    """Parameter overrides from a name → value dict."""
    return [Parameter(k, value=v) for k, v in values.items()]


def stamp_of(nanoseconds):
    """Convert integer nanoseconds to a builtin_interfaces/Time."""
    return Time(sec=int(nanoseconds // NS), nanosec=int(nanoseconds % NS))


def yaw_quaternion(yaw):
    """Return (x, y, z, w) of a rotation by ``yaw`` about +z."""
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


class Rig:
    """A sim and/or planner plus a rogue client; see the module docstring."""

    def __init__(self, sim=True, planner=False, **params):
        self.values = dict(FAST, **params)
        self.executor = SingleThreadedExecutor()
        self.client = GoalClient('rogue_client')
        self.executor.add_node(self.client)
        node = self.client
        self.pose_pub = node.create_publisher(PoseStamped, 'striker/strike_pose', 10)
        self.vel_pub = node.create_publisher(TwistStamped, 'striker/cmd_vel', 10)
        self.set_pub = node.create_publisher(Pose2DMsg, 'sim/set_pose', 10)
        self.odoms, self.poses, self.cmd_vels, self.sim_statuses = [], [], [], []
        self.sim_last = []   #: per status: the last refusal's key and stamp (not counts)
        node.create_subscription(Odometry, 'puck/odom', self.odoms.append, 10)
        node.create_subscription(
            Pose2DMsg, 'puck/pose', lambda m: self.poses.append((time.monotonic(), m)), 10)
        node.create_subscription(TwistStamped, 'striker/cmd_vel', self.cmd_vels.append, 10)
        node.create_subscription(DiagnosticArray, 'diagnostics', self._on_diag, 10)
        self._param_clients = {}
        self.sim = self.planner = None
        if sim:
            self.start_sim()
        if planner:
            self.start_planner()

    # -- nodes -----------------------------------------------------------------------
    def start_sim(self, **params):
        """Start a sim_puck node (rig values, then ``params``) and wait until it is wired."""
        self.sim = SimPuckNode(parameter_overrides=overrides(dict(self.values, **params)))
        self.executor.add_node(self.sim)
        pubs = (self.pose_pub, self.vel_pub, self.set_pub)
        assert self.spin_until(
            lambda: all(p.get_subscription_count() > 0 for p in pubs) and self.odoms, 10.0), (
            'sim did not connect')
        return self.sim

    def kill_sim(self):
        """Destroy the sim node (as if its process died)."""
        self.executor.remove_node(self.sim)
        self.sim.destroy_node()
        self.sim = None

    def start_planner(self, **params):
        """Start an impulse_planner node and wait until it takes goals."""
        self.planner = PlannerNode(parameter_overrides=overrides(dict(self.values, **params)))
        self.executor.add_node(self.planner)
        goal_pub = self.client._goal_pub
        assert self.spin_until(lambda: goal_pub.get_subscription_count() > 0, 10.0), (
            'planner did not connect')
        return self.planner

    def kill_planner(self):
        """Destroy the planner node (as if its process died)."""
        self.executor.remove_node(self.planner)
        self.planner.destroy_node()
        self.planner = None

    def close(self):
        """Stop the executor, then destroy every node."""
        self.executor.shutdown()
        for n in (self.sim, self.planner, self.client):
            if n is not None:
                n.destroy_node()

    # -- spinning --------------------------------------------------------------------
    def spin_for(self, seconds):
        """Spin for ``seconds``."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.005)

    def spin_until(self, predicate, timeout):
        """Spin until ``predicate()`` holds or ``timeout`` [s] passes; return its value."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.005)
        return bool(predicate())

    # -- what the sim says -------------------------------------------------------------
    def _on_diag(self, msg):
        for st in msg.status:
            if st.name == COMMANDS:
                values = {k.key: k.value for k in st.values}
                self.sim_last.append({k: values.pop(k) for k in LAST if k in values})
                self.sim_statuses.append(
                    (st.message, {k: int(v) for k, v in values.items()}, st.level))

    def counts(self):
        """Values of the latest "sim_puck: commands" status (zeros before the first)."""
        if not self.sim_statuses:
            return {'accepted': 0, 'refused': 0}
        return dict(self.sim_statuses[-1][1])

    def count(self, key):
        """One count of the latest status: accepted, refused or a refusal key."""
        name = key if key in ('accepted', 'refused') else f'refused_{key}'
        return self.counts().get(name, 0)

    def messages(self):
        """Messages of every "sim_puck: commands" status so far."""
        return [m for m, _, _ in self.sim_statuses]

    # -- rogue commands ----------------------------------------------------------------
    def now_ns(self):
        """Integer nanoseconds of the (shared) system clock."""
        return self.client.get_clock().now().nanoseconds

    def stamp(self, offset=0.0):
        """Return the stamp ``offset`` seconds from now."""
        return stamp_of(self.now_ns() + int(round(offset * NS)))

    def send_pose(self, stamp, contact, quaternion, frame='odom'):
        """Publish a raw strike_pose."""
        ps = PoseStamped()
        ps.header.stamp, ps.header.frame_id = stamp, frame
        ps.pose.position.x, ps.pose.position.y = (float(c) for c in contact)
        o = ps.pose.orientation
        o.x, o.y, o.z, o.w = (float(q) for q in quaternion)
        self.pose_pub.publish(ps)
        return ps

    def send_vel(self, stamp, velocity, frame='odom', linear_z=0.0, angular_z=0.0):
        """Publish a raw cmd_vel."""
        tw = TwistStamped()
        tw.header.stamp, tw.header.frame_id = stamp, frame
        tw.twist.linear.x, tw.twist.linear.y = (float(v) for v in velocity)
        tw.twist.linear.z, tw.twist.angular.z = float(linear_z), float(angular_z)
        self.vel_pub.publish(tw)
        return tw

    def geometry(self, speed, approach=0.0):
        """Contact, inward-normal quaternion and velocity of a clean strike along ``approach``."""
        centre, r = self.sim.puck.pose, self.sim.setup.obj.radius
        c, s = math.cos(approach), math.sin(approach)
        contact = (centre.x - r * c, centre.y - r * s)
        return contact, yaw_quaternion(approach), (speed * c, speed * s)

    def strike(self, speed=0.5, stamp=None, approach=0.0, pose=True, vel=True, settle=0.15,
               **override):
        """
        Publish one strike command, clean unless overridden; return its stamp.

        ``override`` may set contact, quaternion, velocity, frame (both halves),
        pose_frame, vel_frame, pose_stamp, vel_stamp, linear_z, angular_z.
        """
        contact, quaternion, velocity = self.geometry(speed, approach)
        stamp = stamp or self.stamp()
        frame = override.get('frame', 'odom')
        if pose:
            self.send_pose(override.get('pose_stamp', stamp), override.get('contact', contact),
                           override.get('quaternion', quaternion),
                           override.get('pose_frame', frame))
        if vel:
            self.send_vel(override.get('vel_stamp', stamp), override.get('velocity', velocity),
                          override.get('vel_frame', frame), override.get('linear_z', 0.0),
                          override.get('angular_z', 0.0))
        self.spin_for(settle)
        return stamp

    def teleport(self, x=0.0, y=0.0, theta=0.0):
        """Put the puck at rest at (x, y, θ) via sim/set_pose and wait until it is there."""
        # Via a pose 1 mm off first, so that arriving is seen even when the puck is there now.
        for dx in (1e-3, 0.0):
            target = (float(x) + dx, float(y), float(theta))
            self.set_pub.publish(Pose2DMsg(x=target[0], y=target[1], theta=target[2]))
            assert self.spin_until(
                lambda: not self.sim.puck.sliding
                and (self.sim.puck.pose.x, self.sim.puck.pose.y,
                     self.sim.puck.pose.theta) == target, 5.0), 'teleport did not arrive'

    def wait_rest(self, timeout=10.0):
        """Spin until the sim's puck is at rest; return its pose."""
        assert self.spin_until(lambda: not self.sim.puck.sliding, timeout), 'still sliding'
        return self.sim.puck.pose

    # -- hostile parameters ----------------------------------------------------------
    def param_client(self, node_name, timeout=10.0):
        """Return a ready AsyncParameterClient (of the rogue node) for ``node_name``."""
        pc = self._param_clients.get(node_name)
        if pc is None:
            pc = self._param_clients[node_name] = AsyncParameterClient(self.client, node_name)
        assert self.spin_until(pc.services_are_ready, timeout), (
            f'{node_name}: no parameter services')
        return pc

    def set_params(self, node_name, values, atomically=False, timeout=10.0):
        """
        Set parameters on a running node over its service; return the SetParametersResults.

        Asserts that a reply arrives within ``timeout`` [s]: a set is never left unanswered.
        """
        pc = self.param_client(node_name)
        params = values if isinstance(values, list) else overrides(values)
        future = (pc.set_parameters_atomically(params) if atomically
                  else pc.set_parameters(params))
        assert self.spin_until(future.done, timeout), (
            f'{node_name}: no reply to set_parameters({values}) within {timeout} s')
        response = future.result()
        assert response is not None, f'{node_name}: the set_parameters call failed'
        return [response.result] if atomically else list(response.results)

    def get_params(self, node_name, names, timeout=10.0):
        """
        Read parameters over the node's service; return their values by name.

        The request is sent again every ``GET_RESEND`` [s] until ``timeout`` [s]: a server that
        has not yet matched this client's response reader drops its reply after 100 ms
        (rmw_fastrtps, ros2/rmw_fastrtps#390), as a freshly started, loaded process can. A get
        changes nothing, so sending it twice is harmless; sets are sent once.
        """
        pc = self.param_client(node_name, timeout)
        end = time.monotonic() + timeout
        future = pc.get_parameters(names)
        while not self.spin_until(future.done, min(GET_RESEND, end - time.monotonic())):
            assert time.monotonic() < end, f'{node_name}: no reply to get_parameters'
            future = pc.get_parameters(names)
        return {n: Parameter.from_parameter_msg(ParameterMsg(name=n, value=v)).value
                for n, v in zip(names, future.result().values)}
