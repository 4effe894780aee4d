"""RViz markers of the planner's view: puck, goal ghost, contact, striker arrow, predicted path."""

from __future__ import annotations

import math

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from .msgs import yaw_to_quaternion
from ..mechanics.shapes import is_planar, world_path

NS = 'impulse_ros'
PUCK, GOAL, CONTACT, STRIKER, PATH = range(5)
_HEIGHT = 0.02  # m, drawn thickness of the puck


def _marker(mid, kind, frame, stamp, rgba):
    m = Marker(id=mid, ns=NS, type=kind, action=Marker.ADD)
    m.header.frame_id, m.header.stamp = frame, stamp
    m.color = ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
    m.pose.orientation.w = 1.0
    return m


def _disc(mid, pose, radius, frame, stamp, rgba):
    m = _marker(mid, Marker.CYLINDER, frame, stamp, rgba)
    m.pose.position.x, m.pose.position.y, m.pose.position.z = pose.x, pose.y, 0.5 * _HEIGHT
    m.pose.orientation = yaw_to_quaternion(pose.theta)
    m.scale.x = m.scale.y = 2.0 * radius
    m.scale.z = _HEIGHT
    return m


def _outline(mid, obj, pose, frame, stamp, rgba):
    """Draw a non-symmetric object's outline at ``pose`` (LINE_STRIP): its yaw shows."""
    m = _marker(mid, Marker.LINE_STRIP, frame, stamp, rgba)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    m.points = [Point(x=pose.x + c * x - s * y, y=pose.y + s * x + c * y, z=0.5 * _HEIGHT)
                for x, y in obj.outline()]
    m.scale.x = 0.002
    return m


def _body(mid, obj, pose, frame, stamp, rgba):
    if is_planar(obj):
        return _outline(mid, obj, pose, frame, stamp, rgba)
    return _disc(mid, pose, obj.radius, frame, stamp, rgba)


def build(obj, frame, stamp, pose=None, goal=None, plan=None):
    """Build the MarkerArray of pose, goal and (optional) strike plan; absent parts are deleted."""
    out = MarkerArray()
    if pose is not None:
        out.markers.append(_body(PUCK, obj, pose, frame, stamp, (0.1, 0.2, 0.8, 1.0)))
    if goal is not None:
        out.markers.append(_body(GOAL, obj, goal, frame, stamp, (0.1, 0.8, 0.2, 0.35)))
    if plan is not None:
        c = _marker(CONTACT, Marker.SPHERE, frame, stamp, (1.0, 0.8, 0.0, 1.0))
        c.pose.position.x, c.pose.position.y, c.pose.position.z = (
            plan.strike.contact[0],
            plan.strike.contact[1],
            0.5 * _HEIGHT,
        )
        c.scale.x = c.scale.y = c.scale.z = 0.2 * obj.radius
        a = _marker(STRIKER, Marker.ARROW, frame, stamp, (0.9, 0.1, 0.1, 1.0))
        vx, vy = plan.strike.velocity
        tip = Point(x=plan.strike.contact[0], y=plan.strike.contact[1], z=0.5 * _HEIGHT)
        # Arrow ends at the contact; its length is the distance the striker covers in 0.1 s.
        a.points = [Point(x=tip.x - 0.1 * vx, y=tip.y - 0.1 * vy, z=tip.z), tip]
        a.scale.x, a.scale.y, a.scale.z = 0.1 * obj.radius, 0.25 * obj.radius, 0.3 * obj.radius
        path = _marker(PATH, Marker.LINE_STRIP, frame, stamp, (0.6, 0.6, 0.6, 1.0))
        _, xs, ys, _ = world_path(obj, plan, n=60)
        path.points = [Point(x=float(x), y=float(y), z=0.001) for x, y in zip(xs, ys)]
        path.scale.x = 0.05 * obj.radius
        out.markers += [c, a, path]
    else:
        for mid in (CONTACT, STRIKER, PATH):
            d = _marker(mid, Marker.CUBE, frame, stamp, (0, 0, 0, 0))
            d.action = Marker.DELETE
            out.markers.append(d)
    return out
