"""RViz markers of the planner's view: puck, goal ghost, contact, striker arrow, predicted path."""

from __future__ import annotations

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from ..mechanics.shapes import world_path

NS = 'impulse_ros'
PUCK, GOAL, CONTACT, STRIKER, PATH, TABLE, REACH = range(7)
NEIGHBOUR = 100   #: first id of the neighbours' outlines
_HEIGHT = 0.02  # m, height above the table at which outlines are drawn


def _marker(mid, kind, frame, stamp, rgba):
    m = Marker(id=mid, ns=NS, type=kind, action=Marker.ADD)
    m.header.frame_id, m.header.stamp = frame, stamp
    m.color = ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
    m.pose.orientation.w = 1.0
    return m


def _body(mid, obj, pose, frame, stamp, rgba):
    """Draw a body's outline at ``pose`` (LINE_STRIP, :meth:`Body.outline`)."""
    m = _marker(mid, Marker.LINE_STRIP, frame, stamp, rgba)
    m.points = [Point(x=x, y=y, z=0.5 * _HEIGHT)
                for x, y in (pose.apply(p) for p in obj.outline(48))]
    m.scale.x = 0.002
    return m


def _polyline(mid, points, frame, stamp, rgba, width=0.004):
    """Draw a closed polyline of world points (LINE_STRIP)."""
    m = _marker(mid, Marker.LINE_STRIP, frame, stamp, rgba)
    m.points = [Point(x=float(x), y=float(y), z=0.5 * _HEIGHT) for x, y in
                list(points) + list(points)[:1]]
    m.scale.x = width
    return m


def scene(world, frame, stamp):
    """Build the markers of the world: the cushions, every neighbour, the striker's reach."""
    out = []
    if world.table is not None:
        x0, y0, x1, y1 = world.table.bounds
        out.append(_polyline(TABLE, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)], frame, stamp,
                             (0.4, 0.25, 0.1, 1.0), width=0.02))
    if world.reach is not None:
        out.append(_polyline(REACH, world.reach, frame, stamp, (0.9, 0.5, 0.1, 0.6)))
    for k, (name, (body, pose)) in enumerate(sorted((world.neighbours or {}).items())):
        m = _body(NEIGHBOUR + k, body, pose, frame, stamp, (0.5, 0.5, 0.5, 1.0))
        m.text = name
        out.append(m)
    return out


def build(obj, frame, stamp, pose=None, goal=None, plan=None, world=None, target=None):
    """
    Build the MarkerArray of pose, goal, (optional) strike plan and world; absent parts go.

    ``obj`` is drawn at ``pose``; ``goal`` and ``plan`` are of ``target`` (default ``obj``:
    a neighbour's goal draws that neighbour's body).  ``world`` (a
    :class:`~..mechanics.scene.World`) adds the cushions, the neighbours and the striker's
    reach polygon.
    """
    out = MarkerArray()
    if world is not None:
        out.markers += scene(world, frame, stamp)
    if pose is not None:
        out.markers.append(_body(PUCK, obj, pose, frame, stamp, (0.1, 0.2, 0.8, 1.0)))
    obj = obj if target is None else target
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
