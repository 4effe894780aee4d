"""
Sideways friction of a planar slide: what the symmetric model (§3, straight slides) ignores.

Frames and units: SI, radians; the body frame of the start pose.  ``obj`` is a
:class:`PlanarObject` (its slide samples, :mod:`.slide`, its ``wrench`` and its
``equivalent_disc``).
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .slide import sample

__all__ = ['LateralFriction', 'lateral_friction']


@dataclass(frozen=True)
class LateralFriction:
    """
    How much the friction pushes sideways during a slide (what the symmetric model ignores).

    Frames: the body frame of the start pose.  ``drift`` is the signed offset [m] of the rest
    position from the line of the initial velocity (positive to its left); ``symmetric`` is
    the equivalent disc's straight prediction (distance [m], rotation [rad]) for the same
    initial speed and spin.
    """

    max_ratio: float        #: max |F⊥| / |F| along the slide (F⊥ ⟂ to the CoM velocity)
    mean_ratio: float       #: time average of |F⊥| / |F|
    drift: float            #: [m] lateral offset of the rest position from the initial line
    along: float            #: [m] rest position along the initial velocity
    theta: float            #: [rad] rest yaw
    symmetric: tuple        #: (distance [m], rotation [rad]) of the equivalent disc
    time: np.ndarray        #: [s] sample times
    ratio: np.ndarray       #: |F⊥| / |F| at the samples


def lateral_friction(obj, vx, vy, omega, n=400) -> LateralFriction:
    """
    Quantify the sideways friction of a slide (start body frame; for figures, §5.1).

    Along the slide, the ratio |F⊥|/|F| of the friction component perpendicular to the
    CoM velocity; at rest, the lateral drift from the initial velocity line, beside the
    straight prediction of the equivalent symmetric disc.  Unchecked floats; ``n`` ≥ 2.
    """
    _, (t, x, y, th, wx, wy, om) = sample(obj, vx, vy, omega, n)
    c, s = np.cos(th), np.sin(th)
    vbx = c * wx + s * wy           # CoM velocity in the current body frame
    vby = -s * wx + c * wy
    fx, fy, _ = obj.wrench(vbx, vby, om)
    fn = np.hypot(fx, fy)
    vn = np.hypot(vbx, vby)
    ok = (fn > 0) & (vn > 1e-9 * max(float(vn.max()), 1e-300))
    ratio = np.zeros_like(fn)
    ratio[ok] = np.abs(fx[ok] * vby[ok] - fy[ok] * vbx[ok]) / (fn[ok] * vn[ok])
    v0 = math.hypot(vx, vy)
    ux, uy = (vx / v0, vy / v0) if v0 > 0 else (1.0, 0.0)
    xf, yf = x[-1], y[-1]
    try:
        sym = obj.equivalent_disc().slide(v0, omega)
    except Exception:   # noqa: B902 - the comparison is optional
        sym = (math.nan, math.nan)
    dt = np.diff(t)
    mean = float(np.sum(0.5 * (ratio[1:] + ratio[:-1]) * dt) / max(t[-1], 1e-300))
    return LateralFriction(float(ratio.max()), mean, ux * yf - uy * xf, ux * xf + uy * yf,
                           float(th[-1]), tuple(sym), t, ratio)
