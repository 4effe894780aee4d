"""
The forward slide of a non-symmetric planar object: slip phases, pivot phases, dense output.

Frames and units: SI, radians.  The body frame (REP-103: x forward, y left, yaw CCW) has its
origin at the centre of mass C; :func:`slide` takes the twist (vx, vy, ω) just after the
strike in the body frame of the start pose and returns the rest pose (x, y, θ) of C in that
same frame.  ``obj`` is any object with ``mu_g`` (μ g [m/s²]), ``rho`` (radius of gyration
[m]) and ``dynamics`` (a :class:`.support.Dynamics`), i.e. a :class:`PlanarObject`.

Equations of motion (body frame; F, τ from :mod:`.friction`, homogeneous of degree 0)::

    M (dv/dt + ω ẑ × v) = F(v, ω),        I dω/dt = τ(v, ω).

Unlike the symmetric case (§3) the rest pose is not homogeneous of degree two in the twist:
the Coriolis term ω ẑ × v (the body turning under the velocity) is quadratic.

Time-rescaled variable (why the approach to rest costs nothing).  With ρ = √(I/M),
z = (vx, vy, ρ ω) and λ = |z| = √(2 E / M), the friction power gives dλ/dt = −μ g ψ(d),
ψ = Σ w_i |u_i| / λ > 0 for the direction d = z/λ.  In σ = −ln(λ/λ0)::

    dd/dσ = d + [a(d) + ε e^{−2σ} (d3 d2, −d3 d1, 0)] / ψ(d),      a = (F/μMg, τ/(μMg ρ))
    d(x, y)/dσ = (λ0²/μg) e^{−2σ} R(θ) (d1, d2) / ψ,   dθ/dσ = ε e^{−2σ} d3 / ψ,
    dt/dσ = (λ0/μg) e^{−σ} / ψ,                            ε = λ0² / (μ g ρ).

The flow is smooth in σ (the direction settles exponentially while the pose increments decay
like e^{−2σ}), so an adaptive DOP853 integration (:mod:`.dop853`) on σ ∈ [0, 14] followed by
the analytic tail ∫ e^{−2σ} dσ with the direction frozen (relative remainder < e^{−28}) is
exact to the integrator tolerance.  The state is (d1, d2, d3, x, y, θ, t) scaled by
(1, 1, 1, λ0²/μg, λ0²/μg, ε, λ0/μg).

Sticking (point supports).  A point's slip velocity reaches zero linearly in time while the
body pivots about it; the step size is capped at 0.9 of the predicted time to stick (0.97 once
the slip is below 0.05 λ), the last ≤ max(1e-7, 100× the direction error the step control
allows there) of slip velocity is closed by an Euler step, and then the pivot mode is exact:
rotation about the stuck point p with I_p dω/dt = −μ M g sign(ω) Σ_{j≠p} w_j |r_j − r_p|,
I_p = I + M |r_p|², while the static force it needs, S = M(−ω̇ ẑ × r_p + ω² r_p) − F',
stays within μ w_p M g.  |S| is convex in ω², so it is checked at entry and at rest; a re-slip
point is the root of |S(ω²)| = μ w_p M g, after which sliding resumes with the point slipping
in the consistent direction (:func:`reslip_direction`), integrated in ln|slip| until the slip
reaches 1e-3 λ.  For the point-mass barbell S is purely centripetal and falls with ω, so a
point that sticks stays stuck; one whose centripetal demand exceeds its friction at the
moment it would stick (a strike near the centre of percussion) slips through.

Kinks (polygons).  Where the ICR crosses an edge the wrench is only C¹ (its second
derivative is log-singular there), which an 8th-order step straddles at a loss of accuracy
and of rejected steps.  In the direction d the ICR c = ρ (−d2, d1)/d3 lies on edge k's line
where the linear form n_k · d vanishes, so each step that changes its sign inside the edge
segment is cut to end just past the crossing (cubic Hermite root on the step's end values
and slopes), and the next step starts on the smooth side.

Trace.  A slide asked with a ``record`` list appends one typed record per phase
(:class:`TranslateRecord`, :class:`SlipRecord`, :class:`PivotRecord`); :func:`dense` turns
them into samples, each record sampling itself.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
import math
import threading
from typing import NamedTuple, Optional

import numpy as np

from .dop853 import error_norm, step_function
from ..body import Slide

__all__ = ['PlanarSlide', 'RecentSlides', 'Stick', 'SlipResult', 'PivotResult', 'TranslateRecord',
           'SlipRecord', 'PivotRecord', 'slide', 'slip_phase', 'pivot_phase',
           'reslip_direction', 'dense', 'sample', 'rest_jacobian', 'TOL', 'LOOSE', 'MAX_STEPS']

SIGMA_END = 14.0            #: e^{−2σ} = 7e-13 of the pose increments are left to the tail
STICK = 1e-7                #: slip speed (in units of λ) below which a point is taken as stuck
NUDGE = 1e-9                #: slip speed given to a point that must re-slip
TOL = 1e-11                 #: integrator tolerance on the scaled state (all components O(1))
LOOSE = 1e-8                #: tolerance of the slides behind finite-difference Jacobians
GROW_TO = 1e-3              #: re-slip: integrate in ln|slip| until the slip speed reaches this
NEAR_STICK = 0.05           #: stick approach: aim at the predicted stick below this slip speed
STICK_MAX = 1e-4            #: largest slip speed ever taken as stuck (loose tolerances, late σ)
RECENT = 8                  #: slides an object remembers (:class:`RecentSlides`)
#: Integrator steps after which a slip phase is given up (ValueError): a slide of hundreds of
#: turns takes a few thousand; only a flow the integrator cannot follow takes more.
MAX_STEPS = 100_000


# -- results and trace records -----------------------------------------------------------------
@dataclass(frozen=True)
class PlanarSlide(Slide):
    """A :class:`~..body.Slide` (body frame of the start pose) and how it ended."""

    pivot: int = -1     #: index of the support point the slide ended pivoting on, or −1
    steps: int = 0      #: accepted integrator steps (cost indicator)


class RecentSlides:
    """
    The last :data:`RECENT` slides of one object, by twist, μ g and tolerance.

    A planner slides the twist it has just solved for again to build its plan (the inverse's
    last iterate, a chain's legs): the slide is a pure function of those, so the answer is
    the same bit for bit, at no cost.  Thread-safe (a report's analysis slides alongside).
    """

    def __init__(self):
        self._slides = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key):
        """Return the :class:`PlanarSlide` remembered under ``key``, or None."""
        with self._lock:
            return self._slides.get(key)

    def put(self, key, result):
        """Remember ``result`` under ``key``, forgetting the oldest beyond :data:`RECENT`."""
        with self._lock:
            self._slides[key] = result
            if len(self._slides) > RECENT:
                self._slides.popitem(last=False)

    def clear(self):
        """Forget every slide (a benchmark timing the same slide again clears it first)."""
        with self._lock:
            self._slides.clear()


class Stick(NamedTuple):
    """A support point that stuck at the end of a slip phase."""

    point: int          #: index of the support point
    direction: list     #: unit direction d = (vx, vy, ρω)/λ of the pivoting twist
    lam: float          #: energy speed λ [m/s] at the stick


class SlipResult(NamedTuple):
    """One slip phase, in the body frame of its start."""

    x: float            #: [m]
    y: float            #: [m]
    theta: float        #: [rad]
    t: float            #: [s]
    stuck: Optional[Stick]  #: None: slid to rest
    steps: int          #: accepted integrator steps


class PivotResult(NamedTuple):
    """One pivot phase, in the body frame of its start."""

    x: float            #: [m]
    y: float            #: [m]
    theta: float        #: [rad]
    t: float            #: [s]
    twist: Optional[tuple]  #: body twist (vx, vy, ω) at re-slip, None: at rest pivoting


class TranslateRecord(NamedTuple):
    """Trace of a pure translation (straight, eq. 27)."""

    vx: float           #: [m/s]
    vy: float           #: [m/s]
    duration: float     #: [s]

    def samples(self, frame, obj, emit, sub):
        """Emit 64 samples of the phase from ``frame`` (x0, y0, θ0, t0); return the end frame."""
        x0, y0, th0, t0 = frame
        vx, vy, dur = self
        for tau in np.linspace(0.0, 1.0, 64):
            f = tau - 0.5 * tau * tau
            emit(t0 + tau * dur, x0 + f * dur * vx, y0 + f * dur * vy, th0,
                 (1 - tau) * vx, (1 - tau) * vy, 0.0)
        return frame


class PivotRecord(NamedTuple):
    """Trace of a pivot about a stuck support point."""

    point: int          #: index of the pinned point
    omega: float        #: [rad/s] at entry
    alpha: float        #: α̂ [1/m]: ω̇ = −sign(ω) μ g α̂
    x_end: float        #: ω²/μg [m] at exit (0: came to rest)
    dth: float          #: [rad] rotation of the phase
    dt: float           #: [s] duration of the phase

    def samples(self, frame, obj, emit, sub):
        """Emit 64 samples of the exact rotation; return the end frame."""
        x0, y0, th0, t0 = frame
        mg = obj.mu_g
        c0, s0 = math.cos(th0), math.sin(th0)
        px, py = obj.dynamics.points[self.point]
        om, alpha = self.omega, self.alpha
        wx, wy = x0 + c0 * px - s0 * py, y0 + s0 * px + c0 * py   # pinned point
        for tau in np.linspace(0.0, 1.0, 64):
            tt = tau * self.dt
            sgn = 1.0 if om > 0 else -1.0
            w = om - sgn * mg * alpha * tt
            a = om * tt - 0.5 * sgn * mg * alpha * tt * tt
            c, s = math.cos(a), math.sin(a)
            rx, ry = x0 - wx, y0 - wy
            cx, cy = wx + c * rx - s * ry, wy + s * rx + c * ry
            # Velocity of C: ω ẑ × (C − pivot).
            emit(t0 + tt, cx, cy, th0 + a, -w * (cy - wy), w * (cx - wx), w)
        c, s = math.cos(self.dth), math.sin(self.dth)
        rx, ry = x0 - wx, y0 - wy
        return wx + c * rx - s * ry, wy + s * rx + c * ry, th0 + self.dth, t0 + self.dt


class SlipRecord(NamedTuple):
    """Trace of a slip phase: accepted σ steps with their states and slopes (σ = ∞: rest)."""

    lam0: float         #: λ0 [m/s] at the phase start
    eps0: float         #: ε = λ0²/(μ g ρ)
    sigma: list         #: σ of the accepted steps
    states: list        #: scaled states (module docstring) at those σ
    slopes: list        #: their σ derivatives

    def samples(self, frame, obj, emit, sub):
        """Emit cubic Hermite samples in σ (``sub`` per step); return the end frame."""
        x0, y0, th0, t0 = frame
        mg, rho = obj.mu_g, obj.rho
        c0, s0 = math.cos(th0), math.sin(th0)
        lam0, eps0, sgs, ys, fs = self
        l0, tsc = lam0 * lam0 / mg, lam0 / mg
        for k in range(len(sgs) - 1):
            sa, sb = sgs[k], sgs[k + 1]
            for u, yy in _hermite(sa, sb, ys[k], ys[k + 1], fs[k], fs[k + 1], sub):
                sg = math.inf if math.isinf(sb) else sa + u * (sb - sa)
                lam = 0.0 if math.isinf(sg) else lam0 * math.exp(-sg)
                d = yy[:3] / np.linalg.norm(yy[:3])
                th = eps0 * yy[5]
                vbx, vby = lam * d[0], lam * d[1]
                thw = th0 + th
                lx, ly = l0 * yy[3], l0 * yy[4]
                emit(t0 + tsc * yy[6], x0 + c0 * lx - s0 * ly, y0 + s0 * lx + c0 * ly, thw,
                     math.cos(thw) * vbx - math.sin(thw) * vby,
                     math.sin(thw) * vbx + math.cos(thw) * vby, lam * d[2] / rho)
        yl = ys[-1]
        lx, ly = l0 * yl[3], l0 * yl[4]
        return (x0 + c0 * lx - s0 * ly, y0 + s0 * lx + c0 * ly, th0 + eps0 * yl[5],
                t0 + tsc * yl[6])


def _hermite(sa, sb, ya, yb, fa, fb, sub):
    """(u, state) samples of the cubic Hermite in σ on [sa, sb) (just the end if sb = ∞)."""
    yb = np.array(yb)
    if math.isinf(sb):
        return [(1.0, yb)]
    ya, fa, fb = np.array(ya), np.array(fa), np.array(fb)
    hh = sb - sa
    out = []
    for u in np.linspace(0.0, 1.0, sub, endpoint=False):
        h00, h10 = 2 * u ** 3 - 3 * u ** 2 + 1, u ** 3 - 2 * u ** 2 + u
        h01, h11 = -2 * u ** 3 + 3 * u ** 2, u ** 3 - u ** 2
        out.append((u, h00 * ya + h10 * hh * fa + h01 * yb + h11 * hh * fb))
    return out


# -- the slide ---------------------------------------------------------------------------------
def _advance(frame, phase):
    """Return ``frame`` advanced by a phase's (x, y, θ, t), given in the frame of its start."""
    x, y, th, t = frame
    c, s = math.cos(th), math.sin(th)
    return (x + c * phase.x - s * phase.y, y + s * phase.x + c * phase.y, th + phase.theta,
            t + phase.t)


def slide(obj, vx, vy, omega, record=None, tol=TOL) -> PlanarSlide:
    """
    Return the :class:`PlanarSlide` after the body twist (vx, vy [m/s], ω [rad/s]).

    Unchecked numbers (the callers validate; used as Python floats).  ``record``: a list that
    receives the trace records (module docstring), or None; ``tol``: the integrator tolerance
    on the scaled state.
    An object with ``recent_slides`` (:class:`RecentSlides`) answers a repeated slide from it.
    """
    # Python floats: np.float64 arithmetic makes the unrolled integrator ~3x slower.
    vx, vy, omega = float(vx), float(vy), float(omega)
    recent = getattr(obj, 'recent_slides', None) if record is None else None
    if recent is None:
        return _slide(obj, vx, vy, omega, record, tol)
    key = (vx, vy, omega, tol, obj.mu_g, obj.rho)
    out = recent.get(key)
    if out is None:
        out = _slide(obj, vx, vy, omega, None, tol)
        recent.put(key, out)
    return out


def _slide(obj, vx, vy, omega, record, tol):
    """:func:`slide` itself."""
    mg, rho = obj.mu_g, obj.rho
    if omega == 0.0:
        speed2 = vx * vx + vy * vy
        if speed2 == 0.0:
            return PlanarSlide(0.0, 0.0, 0.0, 0.0, -1, 0)
        # Pure translation: the pressure centre is C, so no torque: straight, eq. 27.
        speed = math.sqrt(speed2)
        dist = 0.5 * speed / mg
        if record is not None:
            record.append(TranslateRecord(vx, vy, speed / mg))
        return PlanarSlide(dist * vx, dist * vy, 0.0, speed / mg, -1, 0)
    accel = obj.dynamics.accel_fn()
    frame = (0.0, 0.0, 0.0, 0.0)
    tw = (vx, vy, omega)
    steps, pivot = 0, -1
    ignore, last = -1, math.inf
    # Slip / pivot phases.  Usually ≤ 3, but a fast-spinning barbell on a slippery surface
    # touches zero slip at an end every half turn and slips through (the centripetal
    # demand exceeds the friction), so the count grows like the number of turns (~1000
    # for μ = 0.001): no cap.  Every cycle ends the slide or lowers λ (an entry into a
    # pivot without a lower λ than the last one holds the point, see pivot_phase).
    while True:
        lam = math.sqrt(tw[0] ** 2 + tw[1] ** 2 + (rho * tw[2]) ** 2)
        if lam == 0.0:
            break
        d = [tw[0] / lam, tw[1] / lam, rho * tw[2] / lam]
        res = slip_phase(obj, accel, d, lam, record, ignore, tol)
        steps += res.steps
        frame = _advance(frame, res)
        if res.stuck is None:
            pivot = -1
            break
        i, d_end, lam_end = res.stuck
        # A re-slip that re-sticks its own point without one integrator step: at this
        # tolerance the slip cannot grow, so the point holds (no zero-progress cycle).
        hold = (i == ignore and res.steps == 0) or lam_end >= last
        last = lam_end
        out = pivot_phase(obj, i, d_end, lam_end, record, tol, hold)
        frame = _advance(frame, out)
        if out.twist is None:
            pivot = i
            break
        tw = out.twist
        ignore = i          # the nudged point slips away: do not re-stick it at once
    return PlanarSlide(frame[0], frame[1], frame[2], frame[3], pivot, steps)


# -- the slip phase: right-hand sides and step checks ------------------------------------------
class _EtaBreak(Exception):
    """The slip speed of the tracked point stopped being monotonic (leave the ln-slip mode)."""


def _make_rhs(accel, eps0):
    """Return the σ right-hand side of the scaled state (module docstring)."""
    exp, cos, sin, sqrt = math.exp, math.cos, math.sin, math.sqrt

    def rhs(sg, y):
        d1, d2, d3 = y[0], y[1], y[2]
        n = sqrt(d1 * d1 + d2 * d2 + d3 * d3)
        d1, d2, d3 = d1 / n, d2 / n, d3 / n
        a1, a2, a3, psi = accel(d1, d2, d3)
        inv = 1.0 / psi
        e1 = exp(-sg)
        e2 = e1 * e1
        cor = eps0 * e2
        g = e2 * inv
        th = eps0 * y[5]
        c, s = cos(th), sin(th)
        return [d1 + (a1 + cor * d3 * d2) * inv, d2 + (a2 - cor * d3 * d1) * inv,
                d3 + a3 * inv, g * (c * d1 - s * d2), g * (s * d1 + c * d2), g * d3,
                e1 * inv]
    return rhs


def _make_eta_rhs(rhs, point, sgn):
    """
    Return the right-hand side in η = ±ln q of the state with σ appended (slip q of ``point``).

    dσ/dη = ±1 / (d ln q/dσ); raises :class:`_EtaBreak` where q stops being monotonic.
    """
    xr, yr, _ = point

    def fun(eta, z):
        f = rhs(z[7], z)
        qx, qy = z[0] - z[2] * yr, z[1] + z[2] * xr
        dl = (qx * (f[0] - f[2] * yr) + qy * (f[1] + f[2] * xr)) / (qx * qx + qy * qy)
        g = sgn / dl
        if not 0.0 < g < 1e3:
            raise _EtaBreak
        f.append(1.0)
        return [v * g for v in f]
    return fun


def _slip(point, y, f):
    """Slip speed q of a support point (units of λ) and dq/dσ."""
    xr, yr, _ = point
    qx, qy = y[0] - y[2] * yr, y[1] + y[2] * xr
    qn = math.sqrt(qx * qx + qy * qy)
    if qn == 0.0:
        return 0.0, -1.0
    return qn, (qx * (f[0] - f[2] * yr) + qy * (f[1] + f[2] * xr)) / qn


def _crossed(pts, y0, y1, skip):
    """Whether any point but ``skip`` reverses its slip over a step (it stuck inside)."""
    for i, (xr, yr, _) in enumerate(pts):
        if i == skip:
            continue
        q0x, q0y = y0[0] - y0[2] * yr, y0[1] + y0[2] * xr
        q1x, q1y = y1[0] - y1[2] * yr, y1[1] + y1[2] * xr
        if q0x * q1x + q0y * q1y <= 0.0:
            return True
    return False


def _error(tol, y0, y1, e5, e3, h, sg):
    """Hairer's error measure of a step, weighted as the components matter for the rest pose."""
    # Errors in the direction (and in σ, the η modes' extra state) matter only through
    # later pose increments ∝ e^{−2σ}.
    wd = tol * min(math.exp(2.0 * sg), 1e6)
    wt = tol * min(math.exp(sg), 1e6)
    weights = (wd, wd, wd, tol, tol, tol, wt, wd)
    scale = [(max(abs(a), abs(b)) + 1.0) * w for a, b, w in zip(y0, y1, weights)]
    return error_norm(e5, e3, scale, h)


def _hermite_root(g0, g1, s0, s1):
    """Root u ∈ (0, 1) of the cubic Hermite with end values g0, g1 and end slopes s0, s1."""
    lo, hi = 0.0, 1.0
    u = g0 / (g0 - g1)
    for _ in range(30):     # safeguarded Newton on the Hermite cubic
        v = 1.0 - u
        gu = (g0 * (1 + 2 * u) * v * v + s0 * u * v * v + g1 * u * u * (3 - 2 * u)
              - s1 * u * u * v)
        if (gu > 0.0) == (g0 > 0.0):
            lo = u
        else:
            hi = u
        du = (6 * u * v * (g1 - g0) + s0 * v * (1 - 3 * u)
              + s1 * u * (3 * u - 2))
        un = u - gu / du if du != 0.0 else 0.5 * (lo + hi)
        if not lo < un < hi:
            un = 0.5 * (lo + hi)
        if abs(un - u) < 1e-13:
            break
        u = un
    return u


def _kink(kinks, rho, y0, f0, y1, f1, h):
    """
    Return (step ending just past the first ICR crossing of an edge in h, its edge), or None.

    The crossing of edge k is a zero of the linear G_k = n_k · d (module docstring).
    """
    first = best = None
    for n1, n2, n3, ax, ay, tx, ty, ln in kinks:
        g0 = n1 * y0[0] + n2 * y0[1] + n3 * y0[2]
        g1 = n1 * y1[0] + n2 * y1[1] + n3 * y1[2]
        if (g0 > 0.0) == (g1 > 0.0) or g0 == 0.0:
            continue
        u = _hermite_root(g0, g1, h * (n1 * f0[0] + n2 * f0[1] + n3 * f0[2]),
                          h * (n1 * f1[0] + n2 * f1[1] + n3 * f1[2]))
        if first is not None and u >= first:
            continue
        # Only a crossing of the edge segment itself is a kink (the line elsewhere is
        # not): the ICR c = ρ (−d2, d1) / d3 at the crossing, projected on the edge.
        dm = [y0[m] + u * (y1[m] - y0[m]) for m in range(3)]
        if dm[2] == 0.0:
            continue
        cx, cy = -rho * dm[1] / dm[2], rho * dm[0] / dm[2]
        along = (cx - ax) * tx + (cy - ay) * ty
        if 0.0 <= along <= ln:
            first, best = u, (n1, n2, n3, g1 > 0.0)
    # A crossing in the first or last 1e-4 of a step straddles the kink by too little to matter.
    if first is None or not 1e-4 < first < 1.0 - 1e-4:
        return None
    return first * h * (1.0 + 1e-6), best


def _grow(err):
    """Return the step factor after an accepted step of error ``err`` (8th order)."""
    return min(10.0, 0.9 * err ** (-1.0 / 8.0)) if err > 0.0 else 10.0


def _past_kink(edge, y1, f1, h, h_full):
    """
    Return a longer step when a cut step landed short of its kink (Newton on G), else None.

    Only a step longer than ``h`` and no longer than ``h_full``, the step the kink was found
    in: a Newton step that G's slope sends backwards or beyond (G nearly flat at the
    crossing) is no better guess than the cut itself.
    """
    n1, n2, n3, side = edge
    g = n1 * y1[0] + n2 * y1[1] + n3 * y1[2]
    if (g > 0.0) == side:
        return None
    slope = n1 * f1[0] + n2 * f1[1] + n3 * f1[2]
    if slope == 0.0:
        return None
    longer = h + (-g / slope + 1e-6 * h)
    return longer if h < longer <= h_full else None


# -- the slip phase: the integration -----------------------------------------------------------
class _Slip:
    """State of one slip phase's integration (:func:`slip_phase`); dropped with the call."""

    def __init__(self, obj, accel, d, lam0, record, ignore, tol):
        self.rho, self.tol = obj.rho, tol
        self.eps0 = lam0 * lam0 / (obj.mu_g * obj.rho)
        self.pts, self.kinks = obj.dynamics.stick, obj.dynamics.kinks
        self.rhs = _make_rhs(accel, self.eps0)
        self.step7, self.step8 = step_function(7), step_function(8)
        self.y = list(d) + [0.0, 0.0, 0.0, 0.0]
        self.sg, self.h, self.h_eta, self.steps = 0.0, 0.05, 1.0, 0
        self.f = self.rhs(self.sg, self.y)
        self.rec = None
        if record is not None:
            self.rec = SlipRecord(lam0, self.eps0, [self.sg], [list(self.y)], [list(self.f)])
            record.append(self.rec)
        self.stuck = -1
        self.mode = None        # None: σ; else (point, +1 grow / −1 approach, η target)
        if self.pts and ignore >= 0 and _slip(self.pts[ignore], self.y, self.f)[0] < GROW_TO:
            self.mode = (ignore, 1.0, math.log(GROW_TO))
        self.skip = ignore

    def accept(self, y, sg, f):
        """Take an accepted step's end state (and trace it)."""
        self.steps += 1
        self.y, self.sg, self.f = y, sg, f
        if self.rec is not None:
            self.rec.sigma.append(sg)
            self.rec.states.append(list(y))
            self.rec.slopes.append(list(f))

    def run(self):
        """Integrate to σ = SIGMA_END or to a stick (``self.stuck`` ≥ 0)."""
        while self.sg < SIGMA_END:
            if self.steps >= MAX_STEPS:
                raise ValueError(f'slide given up: {MAX_STEPS} integrator steps reached only '
                                 f'σ = {self.sg:.6g} of {SIGMA_END:g} (an object this small '
                                 f'or this fast turns more than the integrator can follow)')
            if self.mode is not None:
                if self.eta_stage():
                    break
                continue
            hmax = self.cap()
            if self.stuck >= 0:
                break
            self.sigma_step(min(self.h, hmax, SIGMA_END - self.sg))

    def eta_stage(self):
        """One step in η = ±ln q of the tracked point; return True when it stuck."""
        i, sgn, target = self.mode
        fun = _make_eta_rhs(self.rhs, self.pts[i], sgn)
        z = self.y + [self.sg]
        eta = sgn * math.log(_slip(self.pts[i], self.y, self.f)[0])
        try:
            fz = fun(eta, z)
        except _EtaBreak:
            self.mode, self.skip = None, -1     # the slip no longer grows: may stick again
            return False
        while True:
            hh = min(self.h_eta, target - eta)
            try:
                z1, fz1, e5, e3 = self.step8(fun, eta, z, fz, hh)
                err = _error(self.tol, z, z1, e5, e3, hh, z[7])
                bad = _crossed(self.pts, z, z1, i) or z1[7] < z[7]
            except _EtaBreak:
                err, bad = math.inf, True
            if (err <= 1.0 and not bad) or hh < 1e-6:
                break
            self.h_eta = hh * (0.5 if bad else max(0.2, 0.9 * err ** (-1.0 / 8.0)))
        if not (err <= 1.0 and not bad):
            self.mode, self.skip = None, -1   # the slip is not monotonic here: back to σ
            return False
        self.h_eta = hh * _grow(err)
        self.accept(z1[:7], z1[7], [v / fz1[7] for v in fz1[:7]])
        if hh >= target - eta:
            self.mode = None
            if sgn < 0.0:
                self.stuck = i
                return True
            self.skip = -1
        return False

    def cap(self):
        """Return the largest σ step before a point could stick; flag a point already stuck."""
        hmax = math.inf
        for i, point in enumerate(self.pts):
            qn, rate = _slip(point, self.y, self.f)
            # Stuck below STICK, or below 100x the error the step control allows in the
            # direction there (else a loose tolerance chatters around the threshold), but
            # never at a slip a step can still resolve (late σ at a loose tolerance would
            # otherwise pin a point that slides at the speed of the whole body).
            stick = min(max(STICK, 100.0 * self.tol * min(math.exp(2.0 * self.sg), 1e6)),
                        STICK_MAX)
            if i == self.skip:
                if qn < 100.0 * stick:
                    continue
                self.skip = -1
            if qn < stick:
                self.stuck = i
                break
            if rate < 0.0:
                # Far from a stick keep 10 % short of the linear prediction; near it aim
                # at the predicted stick itself: the flow is analytic up to it, and the
                # miss is second order in the slip, so q falls quadratically per step.
                hmax = min(hmax, (0.97 if qn < NEAR_STICK else 0.9) * qn / -rate)
        return hmax

    def sigma_step(self, h):
        """One accepted σ step from ``h`` (rejections and kink cuts inside)."""
        y, f, sg = self.y, self.f, self.sg
        h_full, edge, tries = None, None, 0
        while True:
            y1, f1, e5, e3 = self.step7(self.rhs, sg, y, f, h)
            if self.kinks and h_full is None:
                # Before the error test: a step straddling a kink misjudges its error.
                hit = _kink(self.kinks, self.rho, y, f, y1, f1, h)
                if hit is not None:
                    h_full, (h, edge) = h, hit     # end the step just past the kink
                    continue
            err = _error(self.tol, y, y1, e5, e3, h, sg)
            bad = bool(self.pts) and _crossed(self.pts, y, y1, self.skip)
            if (err <= 1.0 and not bad) or h < 1e-13:
                if edge is not None and tries < 4:
                    longer = _past_kink(edge, y1, f1, h, h_full)
                    tries += 1
                    if longer is not None:
                        h = longer
                        continue
                break
            h *= 0.5 if bad else max(0.2, 0.9 * err ** (-1.0 / 8.0))
            h_full, edge, tries = None, None, 0     # the shorter step may stop short
        self.accept(y1, sg + h, f1)
        self.h = h * _grow(err)
        if h_full is not None:
            self.h = max(self.h, h_full - h)    # after a kink, go on with the step cut short

    def finish(self, accel, lam0, mg):
        """Close a stick by one Euler step or add the analytic tail: the :class:`SlipResult`."""
        y, f, sg, eps0 = self.y, self.f, self.sg, self.eps0
        stuck = None
        tail = 1.0
        if self.stuck >= 0:
            # Close the last ≤ STICK of slip velocity by one Euler step, then pin the point.
            xr, yr, _ = self.pts[self.stuck]
            qn, rate = _slip(self.pts[self.stuck], y, f)
            dsg = 0.0 if rate >= 0.0 else qn / -rate
            y = [y[m] + dsg * f[m] for m in range(7)]
            sg += dsg
            qx, qy = y[0] - y[2] * yr, y[1] + y[2] * xr
            dvec = [y[0] - qx, y[1] - qy, y[2]]
            n = math.sqrt(sum(v * v for v in dvec))
            stuck = Stick(self.stuck, [v / n for v in dvec], lam0 * math.exp(-sg))
            tail = 0.0
        # Analytic tail: ∫_{σe}^∞ e^{−2σ} dσ = e^{−2σe}/2 (direction frozen), ∫ e^{−σ} = e^{−σe}.
        n = math.sqrt(y[0] ** 2 + y[1] ** 2 + y[2] ** 2)
        d1, d2, d3 = y[0] / n, y[1] / n, y[2] / n
        psi = accel(d1, d2, d3)[3]
        e2 = tail * 0.5 * math.exp(-2.0 * sg) / psi
        th = eps0 * y[5]
        c, s = math.cos(th), math.sin(th)
        xs = y[3] + e2 * (c * d1 - s * d2)
        ys = y[4] + e2 * (s * d1 + c * d2)
        ths = y[5] + e2 * d3
        ts = y[6] + tail * math.exp(-sg) / psi
        if self.rec is not None and tail:
            self.rec.sigma.append(math.inf)
            self.rec.states.append([d1, d2, d3, xs, ys, ths, ts])
            self.rec.slopes.append([0.0] * 7)
        l0 = lam0 * lam0 / mg
        return SlipResult(xs * l0, ys * l0, ths * eps0, ts * lam0 / mg, stuck, self.steps)


def slip_phase(obj, accel, d, lam0, record=None, ignore=-1, tol=TOL) -> SlipResult:
    """
    Integrate the slip dynamics in σ from direction d and energy speed λ0 [m/s].

    Returns the :class:`SlipResult` in the frame of the phase start; ``accel`` is
    ``obj.dynamics.accel_fn()``.  Near a zero of a support point's slip speed q (in units of λ)
    Coulomb friction is stiff in σ (the slip direction turns on the scale q), so there the
    independent variable is changed to η = ∓ln q with σ carried as an extra state,
    dσ/dη = ∓1 / (d ln q/dσ): the start of a re-slip from a pivot (point ``ignore``, nudged
    to q = 1e-9) then takes a few smooth steps instead of dozens.
    """
    run = _Slip(obj, accel, d, lam0, record, ignore, tol)
    run.run()
    return run.finish(accel, lam0, obj.mu_g)


# -- the pivot phase ---------------------------------------------------------------------------
def _pivot_geometry(points, weights, rho, i, s):
    """α̂ [1/m] (ω̇ = −sign(ω) μ g α̂) and S0 of the static force per unit μMg at point i."""
    rp = points[i]
    others = [j for j in range(len(points)) if j != i]
    dvec = points[others] - rp
    dist = np.hypot(dvec[:, 0], dvec[:, 1])
    w = weights[others]
    alpha = float(np.sum(w * dist)) / (rho ** 2 + float(rp @ rp))
    zr = np.array([-rp[1], rp[0]])
    zd = np.stack([-dvec[:, 1], dvec[:, 0]], axis=1) / dist[:, None]
    s0 = s * alpha * zr + s * np.sum(w[:, None] * zd, axis=0)
    return alpha, s0, rp


def _release(s0, rp, wp, xe, margin):
    """Return x = ω²/μg where the pinned point's static force |S0 + x r_p| saturates (0: never)."""
    if np.hypot(*(s0 + xe * rp)) > wp * (1.0 + margin):
        return xe           # cannot stick: slip through at once
    if np.hypot(*s0) > wp:
        a2, b2 = float(rp @ rp), float(s0 @ rp)
        c2 = float(s0 @ s0) - wp * wp
        disc = max(b2 * b2 - a2 * c2, 0.0)
        x_end = (-b2 - math.sqrt(disc)) / a2
        return min(max(x_end, 0.0), xe)
    return 0.0


def pivot_phase(obj, i, d, lam, record=None, tol=TOL, hold=False) -> PivotResult:
    """
    Exact rotation about the stuck point i; re-slip when its static force saturates.

    Returns the :class:`PivotResult` in the frame of the phase start.

    Marginal sticks.  With x = ω²/μg the static force per unit μMg is S(x) = S0 + x r_p
    (module docstring).  If at entry |S| exceeds the friction μ w_p M g by a relative
    excess e0 while |S| falls with ω (d|S|²/dx > 0, always for the barbell), the point
    slips only until ω has fallen by ∝ e0, at a slip speed ∝ e0², then sticks for good:
    pinning it at once moves the twist by O(e0²) and the rest pose by O(e0³) of the slide
    scale.  So for e0 ≤ √tol (the integrator tolerance) or ``hold`` (the slip phase could
    not make the slip grow at all) the point is held; slipping through instead would
    hand the slip phase a slip below its own stick threshold, which re-sticks it at
    once: a cycle with no progress (issue 15).
    """
    mg, rho, dyn = obj.mu_g, obj.rho, obj.dynamics
    omega = lam * d[2] / rho
    s = 1.0 if omega > 0.0 else -1.0
    alpha, s0, rp = _pivot_geometry(dyn.points, dyn.weights, rho, i, s)
    xe = omega * omega / mg
    margin = 1e-12
    if float(s0 @ rp) + xe * float(rp @ rp) > 0.0:     # |S| falls with ω
        margin = math.inf if hold else max(margin, math.sqrt(tol))
    x_end = _release(s0, rp, float(dyn.weights[i]), xe, margin)
    dth = s * (xe - x_end) / (2.0 * alpha)
    dt = (abs(omega) - math.sqrt(x_end * mg)) / (mg * alpha)
    # CoM turns by Δθ about the pinned point r_p (phase-start frame: pose at the origin).
    c, sn = math.cos(dth), math.sin(dth)
    px, py = rp
    xf = px + c * (-px) - sn * (-py)
    yf = py + sn * (-px) + c * (-py)
    if record is not None:
        record.append(PivotRecord(i, omega, alpha, x_end, dth, dt))
    twist = None
    if x_end > 0.0:
        om = s * math.sqrt(x_end * mg)
        udir = reslip_direction(obj, i, om)
        lam2 = math.sqrt((om * rp[1]) ** 2 + (om * rp[0]) ** 2 + (rho * om) ** 2)
        # Body twist pivoting about r_p, plus a slip of the point in its consistent direction.
        # The nudge is at least 10x what the step control resolves (a loose tolerance
        # cannot follow a slip below its own error; the nudge costs O(nudge) in the pose).
        nudge = max(NUDGE, 10.0 * tol)
        twist = (om * rp[1] + nudge * lam2 * udir[0], -om * rp[0] + nudge * lam2 * udir[1], om)
    return PivotResult(xf, yf, dth, dt, twist)


def reslip_direction(obj, i, om):
    """
    Direction û in which the pinned point i starts to slip when its static force saturates.

    With the point at rest, its slip acceleration is du/dt = b − c K û (body frame), where
    b = F_o/M − ω² r_p + (τ_o/I) ẑ × r_p holds the kinetic friction (F_o, τ_o) of the other
    points and the centripetal term, c = μ w_p M g and K the contact inverse-inertia matrix
    of r_p.  Friction opposes the slip, so a consistent start has du/dt = k û with k > 0:
    û = (k 𝟙 + c K)⁻¹ b, |û| = 1 (one root in k, as |(k 𝟙 + c K)⁻¹ b| falls from |S|/c > 1
    to 0).  Starting along that û keeps the slip direction smooth from the first step (any
    other start turns it on the time scale |u|/k, which costs hundreds of tiny steps).
    """
    mug, rho = obj.mu_g, obj.rho
    points, weights = obj.dynamics.points, obj.dynamics.weights
    rp = points[i]
    fo = np.zeros(2)
    to = 0.0
    sg = 1.0 if om > 0.0 else -1.0
    for j, (r, w) in enumerate(zip(points, weights)):
        if j == i:
            continue
        d = r - rp
        u = sg * np.array([-d[1], d[0]]) / math.hypot(*d)
        fo -= mug * w * u
        to -= mug * w * (r[0] * u[1] - r[1] * u[0])
    zr = np.array([-rp[1], rp[0]])
    b = fo - om * om * rp + (to / rho ** 2) * zr
    ck = mug * float(weights[i]) * (np.eye(2) + np.outer(zr, zr) / rho ** 2)
    nb = math.hypot(*b)
    if nb == 0.0:
        return np.array([1.0, 0.0])

    def excess(k):
        return math.hypot(*np.linalg.solve(k * np.eye(2) + ck, b)) - 1.0
    lo, hi = 0.0, nb
    if excess(lo) <= 0.0:
        return b / nb
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if excess(mid) > 0.0:
            lo = mid
        else:
            hi = mid
    u = np.linalg.solve(hi * np.eye(2) + ck, b)
    return u / math.hypot(*u)


# -- dense output ------------------------------------------------------------------------------
def dense(obj, record, sub=12):
    """Dense samples [t, x, y, θ, vx, vy, ω] (arrays, start frame, world-aligned velocities)."""
    cols = [[] for _ in range(7)]

    def emit(*row):
        for col, val in zip(cols, row):
            col.append(val)
    frame = (0.0, 0.0, 0.0, 0.0)
    for item in record:
        frame = item.samples(frame, obj, emit, sub)
    arr = [np.array(col) for col in cols]
    order = np.argsort(arr[0], kind='stable')
    return [a[order] for a in arr]


def hermite_samples(cols, t):
    """
    Interpolate dense samples [t, x, y, θ, vx, vy, ω] at times ``t`` (array) [s].

    Positions and yaw by cubic Hermite on the sampled velocities (x' = vx, y' = vy, θ' = ω),
    velocities linearly: the dense output's own order, where a linear interpolation of the
    positions would lose two.
    """
    ts = cols[0]
    i = np.clip(np.searchsorted(ts, t, side='right') - 1, 0, len(ts) - 2)
    h = ts[i + 1] - ts[i]
    u = np.where(h > 0.0, (t - ts[i]) / np.where(h > 0.0, h, 1.0), 1.0)
    h00, h10 = (1 + 2 * u) * (1 - u) ** 2, u * (1 - u) ** 2 * h
    h01, h11 = u * u * (3 - 2 * u), u * u * (u - 1) * h
    pos = [h00 * cols[k][i] + h10 * cols[k + 3][i] + h01 * cols[k][i + 1]
           + h11 * cols[k + 3][i + 1] for k in (1, 2, 3)]
    vel = [(1 - u) * cols[k][i] + u * cols[k][i + 1] for k in (4, 5, 6)]
    return pos + vel


def rest_jacobian(obj, vx, vy, omega, rest, tol=TOL, step=1e-4):
    """
    Return ∂(x, y, θ)/∂(vx, vy, ω) (3 × 3) of the rest pose at a twist, on two slides.

    ``rest`` is the twist's own rest pose (x [m], y [m], θ [rad]), slid at ``tol``.  The rest
    pose is constant along the slide's trajectory, R(w0) = P(t) ∘ R(w(t)), so along the
    twist's rate of change ẇ = (μ g a + ω (vy, −vx), ρ ω̇) in z = (vx, vy, ρω) the derivative
    is exact and free, J ẇ = (ω y − vx, −ω x − vy, −ω); forward differences of ``step`` λ
    (λ = |z|) give it along two unit directions normal to ẇ.  Where ẇ vanishes (no friction
    direction: never while sliding) all three directions are differenced.
    """
    rho = obj.rho
    z = np.array([vx, vy, rho * omega])
    lam = float(np.linalg.norm(z))
    a1, a2, a3, _ = obj.dynamics.accel_fn()(*(z / lam))
    rate = np.array([obj.mu_g * a1 + omega * vy, obj.mu_g * a2 - omega * vx, obj.mu_g * a3])
    size = float(np.linalg.norm(rate))
    exact = size > 1e-9 * obj.mu_g
    if exact:
        e0 = rate / size
        axis = np.zeros(3)
        axis[int(np.argmin(np.abs(e0)))] = 1.0
        e1 = axis - (axis @ e0) * e0
        e1 /= np.linalg.norm(e1)
        basis = np.column_stack([e0, e1, np.cross(e0, e1)])
    else:
        basis = np.eye(3)
    jz = np.empty((3, 3))
    base = np.array(rest)
    h = step * lam
    for k in range(3):
        if k == 0 and exact:
            x, y = rest[0], rest[1]
            jz[:, 0] = np.array([omega * y - vx, -omega * x - vy, -omega]) / size
            continue
        p = z + h * basis[:, k]
        r = slide(obj, float(p[0]), float(p[1]), float(p[2]) / rho, None, tol)
        jz[:, k] = (np.array([r.x, r.y, r.theta]) - base) / h
    # J_z B = jz for the orthonormal basis B, and J_w = J_z diag(1, 1, ρ).
    return (jz @ basis.T) * np.array([1.0, 1.0, rho])


def sample(obj, vx, vy, omega, n, tol=TOL):
    """
    Sample a slide at ``n`` times uniform from strike to rest (start body frame).

    Returns (rest :class:`PlanarSlide`, [t, x, y, θ, vx, vy, ω] arrays); velocities are those
    of the centre of mass in the start frame; the last sample is exactly the rest.
    """
    record = []
    rest = slide(obj, vx, vy, omega, record, tol)
    cols = dense(obj, record)
    t = np.linspace(0.0, rest.duration, n)
    x, y, theta, wx, wy, om = hermite_samples(cols, t)
    x[-1], y[-1], theta[-1] = rest.x, rest.y, rest.theta
    om[-1] = wx[-1] = wy[-1] = 0.0
    return rest, [t, x, y, theta, wx, wy, om]
