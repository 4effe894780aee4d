"""
Seeded synthetic pose streams for the rest-detector tests: a puck at rest, struck, at rest.

The slide is the mechanics' exact coupled slide of a ring-supported puck
(v0 [m/s], ω0 [rad/s], μ, g 9.81 m/s²) along a random direction from a random
start pose; the camera is :class:`impulse_ros.sim.Tracker` (Gaussian noise,
dropouts, latency, outliers 5 cm off in a random direction).  A *bump* teleports
the resting puck by ``bump`` [m] in a random direction ``bump_after`` [s] after
the true stop, as a hand would.  Times are delivery times [s] (observation time
plus latency): what the detector sees.
"""
from dataclasses import dataclass
import math

from impulse_ros.goal import RestDetector
from impulse_ros.mechanics import Pose2D, SlidingObject
from impulse_ros.sim.tracker import Tracker
import numpy as np

_PUCKS = {}


def puck(mu):
    """Return a 170 g, 38 mm ring-supported puck on a surface of friction ``mu`` (cached)."""
    key = round(float(mu), 6)
    if key not in _PUCKS:
        _PUCKS[key] = SlidingObject(0.17, 0.038, support='ring', friction=key)
    return _PUCKS[key]


@dataclass
class Stream:
    """A delivered sample stream and the truth behind it."""

    samples: list          #: (t [s], Pose2D) as delivered
    strike: float          #: [s] delivery time of the first sample after the strike
    stop: float            #: [s] delivery time of the (final) true stop
    moving_until: float    #: [s] delivery time of the last sample > 1 mm off the final rest
    rest: Pose2D           #: true final rest pose
    first_stop: float      #: [s] delivery time of the slide's own stop (before a bump)


def slide_stream(seed, rate=50.0, position=1e-3, angle=1e-2, dropout=0.3, outliers=0.2,
                 latency=0.1, v0=None, omega0=None, mu=None, before=1.0, after=1.5,
                 bump=0.0, bump_after=0.1):
    """
    Return a seeded :class:`Stream`: ``before`` [s] at rest, a slide, ``after`` [s] at rest.

    Unset ``v0`` (0.3–3 m/s), ``omega0`` (±20 rad/s) and ``mu`` (0.1–0.5) are drawn
    from the seed.  ``bump`` [m] > 0 teleports the puck ``bump_after`` [s] after the stop.
    """
    rng = np.random.default_rng(seed)
    v0 = rng.uniform(0.3, 3.0) if v0 is None else v0
    omega0 = rng.uniform(-20.0, 20.0) if omega0 is None else omega0
    mu = rng.uniform(0.1, 0.5) if mu is None else mu
    path = puck(mu).trajectory(v0, omega0, n=400)
    x0, y0, th0 = rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-math.pi, math.pi)
    phi = rng.uniform(-math.pi, math.pi)
    c, s = math.cos(phi), math.sin(phi)
    b_dir = rng.uniform(-math.pi, math.pi)
    bx, by = bump * math.cos(b_dir), bump * math.sin(b_dir)
    duration = float(path.t[-1])
    first_stop = before + duration
    bump_time = first_stop + bump_after if bump > 0.0 else math.inf

    def truth(t):
        tau = min(max(t - before, 0.0), duration)
        d = float(np.interp(tau, path.t, path.x))
        th = float(np.interp(tau, path.t, path.theta))
        x, y = x0 + c * d, y0 + s * d
        if t >= bump_time:
            x, y = x + bx, y + by
        return Pose2D(x, y, math.remainder(th0 + th, 2.0 * math.pi))

    tracker = Tracker(position, angle, dropout, latency, outliers, seed=seed + 7919)
    final = truth(math.inf)
    samples, moving_until = [], -math.inf
    end = max(first_stop, bump_time if bump > 0.0 else 0.0) + after
    for k in range(int(end * rate) + 1):
        t = k / rate
        pose = truth(t)
        if math.hypot(pose.x - final.x, pose.y - final.y) > 1e-3:
            moving_until = t + latency
        tracker.observe(t, pose)
        for seen in tracker.due(t + latency):
            samples.append((t + latency, seen))
    strike = next(t for t, _ in samples if t >= before + latency)
    stop = (bump_time if bump > 0.0 else first_stop) + latency
    return Stream(samples, strike, stop, moving_until, final, first_stop + latency)


def still_stream(seed, rate=50.0, position=1e-3, angle=1e-2, dropout=0.3, outliers=0.2,
                 latency=0.1, duration=3.0):
    """Return a puck lying still at a random pose for ``duration`` [s]: (samples, pose)."""
    rng = np.random.default_rng(seed)
    pose = Pose2D(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-3.0, 3.0))
    tracker = Tracker(position, angle, dropout, latency, outliers, seed=seed + 104729)
    samples = []
    for k in range(int(duration * rate) + 1):
        t = k / rate
        tracker.observe(t, pose)
        samples.extend((t + latency, seen) for seen in tracker.due(t + latency))
    return samples, pose


@dataclass
class Outcome:
    """What one :class:`Stream` fed to a detector produced."""

    declared: float        #: [s] first time at rest after the strike's motion (or None)
    restarts: int          #: detector.restarts when rest was first declared
    final_restarts: int    #: detector.restarts at the end of the stream
    estimate: object       #: RestEstimate at the end of the stream (None: not at rest then)
    last: object           #: the last RestEstimate while at rest
    first: object          #: RestEstimate when rest was first declared
    at: dict               #: RestEstimate when the rest first had ≥ n samples, by n
    start: object          #: RestEstimate before the strike


def feed(stream, detector=None, counts=(40, 200)):
    """Feed ``stream`` to ``detector`` as the goal logic does; return the :class:`Outcome`."""
    det = detector if detector is not None else RestDetector()
    det.reset(-math.inf)
    struck, declared, restarts, first, start, last = False, None, None, None, None, None
    at = {}
    for t, pose in stream.samples:
        if not struck and t >= stream.strike:
            struck, start = True, det.estimate()
            det.reset(t, reference=start.pose if start is not None else None)
        det.add(t, pose)
        if not struck or not det.at_rest:
            continue
        est = last = det.estimate()
        if declared is None:
            declared, restarts, first = t, det.restarts, est
        for n in counts:
            if n not in at and est.samples >= n:
                at[n] = est
    return Outcome(declared, restarts, det.restarts, det.estimate(), last, first, at, start)
