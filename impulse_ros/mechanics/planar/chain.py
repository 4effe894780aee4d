"""
Multi-strike planning for non-symmetric planar objects (paper §5.1, §5.4 generalised).

Frames and units: SI, radians.  Strikes are parametrised in the body frame of the object at
rest (origin at the centre of mass C); plans are world-frame :class:`Pose2D` chains.

Why one strike is often not enough.  A strike gives P = M v with its line of action at
I ω / (M |v|) from C, and the contact must lie where that line enters the object with P
inside the striker's friction cone.  For a barbell the line must pass within r sin(atan μ_s)
of an end-disc centre (r the disc radius), so one strike reaches only a thin sheet of the
3-D pose space; for a polygon, lines far from the edge normals are out of the cone.

Strike parametrisation (feasible by construction).  A *feature* is a barbell end disc or a
polygon edge.  A strike on it is u = (u1, u2, s): the contact (disc angle β = u1, or edge
position t = ½ + ½ (1 − 2ε) sin u1), the impulse direction P̂ = cos φ n + sin φ (ẑ × n) at
φ = φ_max sin u2 from the inward normal n, φ_max = 0.7 atan μ_s (a margin inside the cone so
that re-planning after a perturbed strike stays feasible), and the centre-of-mass speed s, so
v = s P̂ and ω = M s (c × P̂) / I.  Approaches blocked by the object itself (the inner faces of
the discs, the far side of a notch) are excluded.  For a barbell the u2 = 0 strikes are pure
pushes through a disc centre (no tangential impulse at all).

Reachable set and seeds.  :class:`StrikeTable` tabulates, once per object and step of a
ladder of striker friction (:func:`table_friction`), the rest poses T_e of a grid of such
strikes (features × contact × φ × energy; the grid is in the energy speed λ = √(2E/M), not
in s, so that spinning strikes are not over-sampled with slides of many turns).  Rest poses
compose in SE(2): k strikes reach T_e1 ∘ … ∘ T_ek from the identity, so the two-strike
reachable set is the table of all pair compositions, held in a k-d tree over the embedding
(x, y, R cos θ, R sin θ) (R the bounding radius; chord distance on the angle, no wrap).  A
goal is looked up directly for two strikes; for three, each first strike e is tried with the
pair nearest to T_e⁻¹ ∘ goal.

Small goals.  A goal smaller than the table's shortest slides (the residual after an imperfect
strike) is nearest to chains that go far out and nearly cancel, and a strike's error grows
with its energy (§5.3), so such a chain would leave a residual as large as the one it fixes.
Slides of small strikes are homogeneous of degree two in the twist and compose additively, so
the chains nearest the goal blown up K-fold, with every speed divided by √K, seed chains of the
residual's own size; all of those seeds are refined and the least energy kept (a seed whose
energy stays above the best found is given up early).

Refinement.  The nearest combinations seed a Gauss–Newton iteration on the 3k strike
parameters with minimum-norm Levenberg–Marquardt steps (3 equations, 3k unknowns).  The
Jacobian is exact in structure: the goal residual of F = A_i ∘ T_i ∘ B_i depends on strike i
only through T_i, so each strike costs one slide and two finite-difference slides per
Jacobian (not 3k; the third direction is exact, :func:`.slide.rest_jacobian`), and the
Jacobian is kept while the residual falls ten-fold per step (chord iterations).  Converged
chains are checked against the striker speed limit and the least total energy wins.
"""
from __future__ import annotations

import math
import threading

import numpy as np
from scipy.spatial import cKDTree

from .impact import approach_blocked, striker_velocity
from .inverse import remember
from .slide import LOOSE, rest_jacobian, slide, TOL
from .support import EDGE_END
from ..body import kinetic_energy
from ..geometry import wrap
from ..striker import Infeasibility, InfeasibleStrike

__all__ = ['StrikeTable', 'features', 'leg_geometry', 'leg_twist', 'solve_legs', 'strike_table',
           'table_friction', 'FRICTION_STEP',
           'compose', 'inverse', 'CHAIN_LADDER', 'EDGE_END', 'MARGIN', 'SPEEDS', 'TABLE_TOL']

MARGIN = 0.7                #: fraction of the friction-cone angle planned strikes may use
#: Table energy speeds λ = |(v, ρ ω)| = √(2E/M) [m/s] (the slide's scale is λ²/μg).
SPEEDS = (0.3, 0.5, 0.75, 1.05, 1.45)
_N_BETA = 24                #: contact angles per barbell disc in the table
_S_MIN = 0.02               #: smallest centre-of-mass speed a refined strike may take [m/s]
TABLE_TOL = 1e-7            #: integrator tolerance of the table's slides (seeds: ~1e-7 relative)
#: A chain's refinement (:func:`solve_legs`): slide tolerance (None: the slide's own), and the
#: residual per metre of goal at which it hands over to the next (the last: converged).
#: Cheap slides while far (1e-6 slides miss by ~1e-5 m: their noise floor is 1e-4).
CHAIN_LADDER = ((1e-6, 1e-4), (LOOSE, 1e-7), (None, 1e-10))


def features(obj):
    """Return the strike features of the object (end discs, edges: :mod:`.support`)."""
    return obj.support.features()


def leg_geometry(obj, feat, u1):
    """Contact c [m] and inward unit normal n of feature ``feat`` at parameter ``u1``."""
    return feat.contact(u1)


def leg_twist(obj, feat, u, phi_max):
    """Body twist (vx, vy [m/s], ω [rad/s]) of strike parameters u on ``feat``."""
    (cx, cy), (nx, ny) = leg_geometry(obj, feat, u[0])
    phi = phi_max * math.sin(u[1])
    cp, sp = math.cos(phi), math.sin(phi)
    px, py = cp * nx - sp * ny, cp * ny + sp * nx
    s = u[2]
    return s * px, s * py, obj.mass * s * (cx * py - cy * px) / obj.inertia


def _rest(obj, tw, tol=None):
    """Rest pose (x, y, θ) of a body twist; ``tol`` None: the slide's default tolerance."""
    if tol is None:
        r = slide(obj, tw[0], tw[1], tw[2])
    else:
        r = slide(obj, tw[0], tw[1], tw[2], None, tol)
    return r.x, r.y, r.theta


def compose(a, b):
    """SE(2) composition a ∘ b of poses (x, y, θ): b expressed in the frame of a."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def inverse(a):
    """SE(2) inverse of the pose a = (x, y, θ)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], -a[2])


class StrikeTable:
    """
    Rest poses of a grid of feasible strikes and of all their pairs (see module docstring).

    ``friction`` is the striker's μ_s (it sets the cone, hence the grid).  Attributes: ``feat``
    (feature index per entry), ``u`` (n, 3) strike parameters, ``twist`` (n, 3), ``pose``
    (n, 3) body-frame rest poses, ``tree`` the k-d tree of the pair compositions.  Raises
    :class:`InfeasibleStrike` (``BLOCKED``) for an object that no strike can reach.
    """

    def __init__(self, obj, friction):
        self.obj, self.friction = obj, float(friction)
        self.mu_g = obj.friction * obj.gravity     #: the surface μ g [m/s²] it was built on
        self.phi_max = MARGIN * math.atan(self.friction)
        self.features = features(obj)
        self.weight = obj.radius
        feat, us = [], []
        for k, f in enumerate(self.features):
            for u1, u2 in f.table_grid(_N_BETA):
                c, n = leg_geometry(obj, f, u1)
                if approach_blocked(obj, c, n):
                    continue
                unit = leg_twist(obj, f, (u1, u2, 1.0), self.phi_max)
                lam1 = math.sqrt(unit[0] ** 2 + unit[1] ** 2 + (obj.rho * unit[2]) ** 2)
                for lam in SPEEDS:
                    feat.append(k)
                    us.append((u1, u2, lam / lam1))
        if not feat:
            # A star with thin spikes: every edge's approach crosses another spike.
            raise InfeasibleStrike('no contact of the object can be struck: on every edge and '
                                   'end the approach of the striker crosses the object '
                                   'itself', Infeasibility.BLOCKED)
        self.feat = np.array(feat)
        self.u = np.array(us)
        self.twist = np.array([leg_twist(obj, self.features[k], u, self.phi_max)
                               for k, u in zip(feat, us)])
        # Seeds only (every chain is refined on accurate slides): a loose tolerance suffices.
        self.pose = np.array([_rest(obj, tw, TABLE_TOL) for tw in self.twist.tolist()])
        p = self.pose
        c, s = np.cos(p[:, 2])[:, None], np.sin(p[:, 2])[:, None]
        px = p[:, 0][:, None] + c * p[:, 0][None, :] - s * p[:, 1][None, :]
        py = p[:, 1][:, None] + s * p[:, 0][None, :] + c * p[:, 1][None, :]
        pt = p[:, 2][:, None] + p[:, 2][None, :]
        self.n = len(p)
        self.tree = cKDTree(np.column_stack([px.ravel(), py.ravel(),
                                             self.weight * np.cos(pt.ravel()),
                                             self.weight * np.sin(pt.ravel())]))
        self._unit_speed = {}

    def embed(self, pose):
        """Embed a pose as (x, y, R cos θ, R sin θ), the k-d tree's coordinates."""
        return (pose[0], pose[1], self.weight * math.cos(pose[2]),
                self.weight * math.sin(pose[2]))

    def speed_factor(self, obj):
        """
        Factor on the speeds s that serves ``obj``'s surface with this table, exactly.

        The rest pose depends on the twist and μ g only through v²/(μ g) and ω/v (the only
        acceleration is μ g, stick and pivot included), so scaling μ g by c and the twist by
        √c keeps every rest pose: the table serves any μ.
        """
        return math.sqrt(obj.friction * obj.gravity / self.mu_g)

    def feasible(self, striker, factor=1.0):
        """
        Boolean mask of the entries within ``striker.max_speed`` (striker speed ∝ s).

        ``factor`` scales the entries' speeds (:meth:`speed_factor`).
        """
        key = float(striker.restitution)
        unit = self._unit_speed.get(key)
        if unit is None:
            cache, unit = {}, np.empty(self.n)
            for i in range(self.n):
                k, (u1, u2, _) = int(self.feat[i]), self.u[i]
                val = cache.get((k, u1, u2))
                if val is None:
                    tw = leg_twist(self.obj, self.features[k], (u1, u2, 1.0), self.phi_max)
                    c, n = leg_geometry(self.obj, self.features[k], u1)
                    vel = striker_velocity(self.obj, striker, np.array(c), np.array(n),
                                           self.obj.mass * np.array(tw[:2]))
                    val = cache[(k, u1, u2)] = math.inf if vel is None else math.hypot(*vel)
                unit[i] = val
            self._unit_speed[key] = unit
        return unit * factor * self.u[:, 2] <= striker.max_speed

    def seeds(self, goal, legs, striker, count, factor=1.0):
        """
        Up to ``count`` seeds [(features, parameters)] of ``legs`` strikes nearest ``goal``.

        ``factor`` scales the speeds (:meth:`speed_factor`), for another surface μ.
        """
        ok = self.feasible(striker, factor)
        g = np.array(self.embed(goal))
        out = []
        if legs == 1:
            p = self.pose
            emb = np.column_stack([p[:, 0], p[:, 1], self.weight * np.cos(p[:, 2]),
                                   self.weight * np.sin(p[:, 2])])
            order = np.argsort(np.sum((emb - g) ** 2, axis=1))
            out = [(i,) for i in order if ok[i]][:count]
        elif legs == 2:
            _, idx = self.tree.query(g, k=min(8 * count, self.n * self.n))
            for m in np.atleast_1d(idx):
                i, j = divmod(int(m), self.n)
                if ok[i] and ok[j]:
                    out.append((i, j))
        else:
            firsts = [i for i in range(self.n) if ok[i]]
            rel = [self.embed(compose(inverse(tuple(self.pose[i])), goal)) for i in firsts]
            dist, idx = self.tree.query(np.array(rel), k=4)
            cands = []
            for a, i in enumerate(firsts):
                for d, m in zip(dist[a], idx[a]):
                    j, k = divmod(int(m), self.n)
                    if ok[j] and ok[k]:
                        cands.append((d, (i, j, k)))
                        break
            out = [c for _, c in sorted(cands)]
        # Diversity: skip near-duplicates of seeds already kept (same features, close grid).
        kept = []
        for combo in out:
            uu = self.u[list(combo)]
            if any(all(self.feat[a] == self.feat[b] for a, b in zip(combo, other))
                   and np.max(np.abs(uu - self.u[list(other)])) < 0.6 for other in kept):
                continue
            kept.append(combo)
            if len(kept) == count:
                break
        return [([int(self.feat[i]) for i in combo],
                 [[self.u[i, 0], self.u[i, 1], factor * self.u[i, 2]] for i in combo])
                for combo in kept]


#: Strike tables stand on a geometric ladder of μ_s with this ratio (:func:`table_friction`).
FRICTION_STEP = 1.05


def table_friction(friction):
    """
    Return the μ_s of the strike table that serves a striker of μ_s ``friction``.

    The ladder's step at or below it (0 for a frictionless striker): a table's strikes keep
    within MARGIN of its own cone, hence within the cone of every striker of larger μ_s, so
    one table serves a learnt μ_s that moves by less than a step, where a table per value
    would cost 0.2–0.5 s and 2–5 MB at every learnt strike, kept for good.
    """
    friction = float(friction)
    if friction <= 0.0:
        return 0.0
    k = math.floor(math.log(friction) / math.log(FRICTION_STEP) + 1e-9)
    return FRICTION_STEP ** k


def strike_table(obj, friction):
    """
    Return the object's :class:`StrikeTable` for striker friction μ_s (built once, cached).

    The table is built on :func:`table_friction` (μ_s): at most one per step of the ladder.
    Shared with :meth:`PlanarObject.with_friction` copies: use :meth:`StrikeTable.speed_factor`.
    It is built on the surface ``obj.strike_surface`` whichever copy asks first: its speeds
    are a fixed ladder, so a table built at another μ holds other rest poses, seeds other
    chains and would make a plan depend on which copy planned first.
    """
    cache = obj.strike_tables
    key = table_friction(friction)
    with _TABLE_LOCK:   # built once, also when a preparing thread and a planning one ask at once
        if key not in cache:
            base = obj if obj.friction == obj.strike_surface else \
                obj.with_friction(obj.strike_surface)
            cache[key] = StrikeTable(base, key)
        return cache[key]


_TABLE_LOCK = threading.RLock()


def _energy(obj, twists):
    """Total kinetic energy [J] given by the strikes of body twists (vx, vy, ω)."""
    return sum(kinetic_energy(obj.mass, obj.inertia, *t) for t in twists)


def _twist_jacobian(obj, feat, u, phi_max):
    """∂twist/∂u (3×3) by central differences of the closed form (no slides)."""
    jac = np.empty((3, 3))
    for k in range(3):
        h = 1e-6 * (1.0 if k < 2 else max(u[2], 0.1))
        up, um = list(u), list(u)
        up[k] += h
        um[k] -= h
        jac[:, k] = (np.array(leg_twist(obj, feat, up, phi_max))
                     - np.array(leg_twist(obj, feat, um, phi_max))) / (2.0 * h)
    return jac


class _Chain:
    """Residual and Jacobian of one chain of strikes (:func:`solve_legs`), dropped with it."""

    _FAILS = (RuntimeError, ValueError, ZeroDivisionError, OverflowError)

    def __init__(self, obj, table, feats, goal):
        self.obj, self.goal = obj, goal
        self.fs = [table.features[k] for k in feats]
        self.phi, self.w = table.phi_max, table.weight
        self.slide_jacobians = None     # per strike ∂rest/∂twist, of the last Jacobian

    def evaluate(self, uu, itol):
        """Return (residual (x, y, R θ) [m], twists, rest poses, prefix poses), or None."""
        obj, goal = self.obj, self.goal
        tws = [leg_twist(obj, f, v, self.phi) for f, v in zip(self.fs, uu)]
        try:
            poses = [_rest(obj, tw, itol) for tw in tws]
        except self._FAILS:
            return None
        pre = [(0.0, 0.0, 0.0)]
        for p in poses:
            pre.append(compose(pre[-1], p))
        f = pre[-1]
        r = np.array([f[0] - goal[0], f[1] - goal[1], self.w * wrap(f[2] - goal[2])])
        return r, tws, poses, pre

    def jacobian(self, uu, cur, itol):
        """Return ∂residual/∂u (3 × 3k): F = A_i ∘ T_i ∘ B_i, one slide block per strike."""
        obj, w = self.obj, self.w
        _, tws, poses, pre = cur
        nl = len(uu)
        blocks, slides = [], []
        suf = (0.0, 0.0, 0.0)
        sufs = [None] * nl
        for i in range(nl - 1, -1, -1):
            sufs[i] = suf
            suf = compose(poses[i], suf)
        for i in range(nl):
            a, t, b = pre[i], poses[i], sufs[i]
            ca, sa = math.cos(a[2]), math.sin(a[2])
            ct, st = math.cos(t[2]), math.sin(t[2])
            qx, qy = ct * b[0] - st * b[1], st * b[0] + ct * b[1]
            dft = np.array([[ca, -sa, ca * -qy - sa * qx],
                            [sa, ca, sa * -qy + ca * qx],
                            [0.0, 0.0, w]])
            js = rest_jacobian(obj, *tws[i], t, TOL if itol is None else itol)
            slides.append(js)
            blocks.append(dft @ js @ _twist_jacobian(obj, self.fs[i], uu[i], self.phi))
        self.slide_jacobians = slides
        return np.hstack(blocks)

    def fresh_jacobian(self, u, cur, itol, loose):
        """Return a Jacobian on the residual's own slides, or on loose ones if it is accurate."""
        try:
            if itol:
                return self.jacobian(u, cur, itol)
            return self.jacobian(u, self.evaluate(u, loose), loose)
        except self._FAILS + (TypeError,):
            return None

    def lm_step(self, u, r, nr, jac, lm, itol, fresh):
        """
        Return (u, evaluation, λ) of a minimum-norm Levenberg–Marquardt step that descends.

        The evaluation is None when none does (after raising λ up to 8 times on a fresh
        Jacobian, tenfold from the least eigenvalue of JJᵀ over its trace; at once on an old
        one).  Steps are capped at 1 rad or 1 m/s (trust region).
        """
        jj = jac @ jac.T
        nl = len(u)
        # λ tr(JJᵀ) below the least eigenvalue of JJᵀ leaves the step as it was (a slide or two
        # per trial for nothing, 4-5 trials in a row on small goals): damping starts there.
        tr = float(np.trace(jj))
        floor = max(1e-8, float(np.linalg.eigvalsh(jj)[0]) / tr) if tr > 0.0 else 1e-8
        for _ in range(8):
            try:
                y = np.linalg.solve(jj + lm * tr * np.eye(3), r)
            except np.linalg.LinAlgError:
                lm = max(10.0 * lm, floor)
                continue
            step = -(jac.T @ y)
            big = float(np.max(np.abs(step)))
            if big > 1.0:               # trust region: ≤ 1 rad or 1 m/s per step
                step *= 1.0 / big
            un = [[u[i][k] + step[3 * i + k] for k in range(3)] for i in range(nl)]
            for v in un:
                v[2] = max(v[2], _S_MIN)
            new = self.evaluate(un, itol)
            if new is not None and float(np.linalg.norm(new[0])) < nr:
                return un, new, lm
            if not fresh:
                break
            lm = max(10.0 * lm, floor)
        return u, None, lm


def _accepted(chain, u, cur, itol, accept):
    """(parameters, twists) when ``accept`` holds on accurate slides, else None."""
    if itol is None:
        return u, cur[1]
    check = chain.evaluate(u, None)
    if check is not None and accept(check[0]):
        return u, check[1]
    return None


def solve_legs(obj, table, feats, u0, goal, max_iter=30, bound=math.inf, accept=None,
               min_drop=None, reach=None):
    """
    Refine the strike parameters of a chain (see module docstring) to reach ``goal``.

    ``feats``: feature index per strike; ``u0``: their starting parameters; ``goal``: the body
    frame pose (x, y, θ) to reach (θ modulo 2π).  Returns (parameters, twists) or None.

    Three stages (:data:`CHAIN_LADDER`): Gauss–Newton on coarse slides (integrator tolerance
    1e-6) down to 1e-4 of the goal scale or their noise floor, on loose ones (1e-8) to 1e-7
    of it (the Jacobian's differences reuse the residual's slides as their base), then chord
    iterations on accurate slides (the default tolerance) to 1e-10 of it.  A chain
    whose kinetic energy [J] stays above ``bound`` (one already found) by more than its
    residual could account for is given up at once.  ``accept(r)``, given the
    residual (x [m], y [m], R × θ [m]), may end the iteration early on accurate slides: a chain
    that comes near enough (a last strike within tolerance, where no exact one exists).
    ``min_drop`` (a fraction) gives up as soon as an accepted step leaves more than that
    fraction of the residual (a chain stalling short of an unreachable goal), and ``reach``
    [m] after the first step when even quadratic convergence from its rate (each later step
    squaring the last one's ratio) would leave the residual above it within ``max_iter``
    (later steps are damped, their rates erratic: they are not judged).
    A converged chain's strikes are remembered as inverse slides (:func:`.inverse.remember`):
    re-planned from where the first strike left the object, the next one starts from its own.
    """
    chain = _Chain(obj, table, feats, goal)
    got = _refine(chain, u0, max_iter, bound, accept, min_drop, reach)
    if got is not None and chain.slide_jacobians is not None:
        for tw, jac in zip(got[1], chain.slide_jacobians):
            remember(obj, tw, _rest(obj, tw), jac)     # the chain's last slides: remembered
    return got


def _evaluated(chain, u, itol):
    """Return (evaluation, |residual|) of :meth:`_Chain.evaluate` at ``itol``, or None."""
    cur = chain.evaluate(u, itol)
    return None if cur is None else (cur, float(np.linalg.norm(cur[0])))


def _refine(chain, u0, max_iter, bound, accept, min_drop, reach=None):
    """Return (parameters, twists) of :func:`solve_legs`'s iteration on ``chain``, or None."""
    obj, goal = chain.obj, chain.goal
    u = [list(v) for v in u0]
    scale = max(math.hypot(goal[0], goal[1]), 0.05)
    (coarse, to_loose), (loose, to_fine), (_, to_end) = CHAIN_LADDER
    tol = to_end * scale
    itol = coarse
    got = _evaluated(chain, u, itol)
    if got is None:
        return None
    cur, nr = got
    jac, lm, start_nr = None, 0.0, nr
    for it in range(max_iter):
        if accept is not None and accept(cur[0]):
            done = _accepted(chain, u, cur, itol, accept)
            if done is not None:
                return done
        for here, there, target in ((coarse, loose, to_loose), (loose, None, to_fine)):
            if itol == here and nr <= target * scale:
                itol = there            # finer slides, keeping the Jacobian
                got = _evaluated(chain, u, itol)
                if got is None:
                    return None
                cur, nr = got
        if itol is None and nr <= tol:
            return u, cur[1]
        if itol is not None and it == max_iter - 1:
            return None             # a step on loose slides that no check would see
        if it == 5 and nr > 0.05 * start_nr:
            return None             # not converging from this seed: let the next one try
        if _energy(obj, cur[1]) > bound * (1.0 + 3.0 * nr / scale):
            return None             # dearer than the chain already found
        fresh = jac is None
        if fresh:
            jac = chain.fresh_jacobian(u, cur, itol, loose)
            if jac is None:
                return None
        un, new, lm = chain.lm_step(u, cur[0], nr, jac, lm, itol, fresh)
        if new is None:
            if not fresh:
                jac = None
                continue
            # No descent even on a fresh Jacobian: the noise floor of this tolerance.
            if itol is None and nr <= 100.0 * tol:
                return u, cur[1]
            if itol != coarse and (itol != loose or nr > 1e-5 * scale):
                return None
            itol = loose if itol == coarse else None
            got = _evaluated(chain, u, itol)
            if got is None:
                return None
            cur, nr = got
            continue
        nn = float(np.linalg.norm(new[0]))
        if min_drop is not None and nn > min_drop * nr:
            return None             # stalling: this goal is out of the chain's reach
        if reach is not None and it == 0 and nn * (nn / nr) ** (2 ** (max_iter - 1) - 2) > reach:
            return None             # even converging quadratically from here: out of reach
        if nn > 0.1 * nr:
            jac = None              # slow progress: refresh the Jacobian
        lm *= 0.3
        u, cur, nr = un, new, nn
    return (u, cur[1]) if itol is None and nr <= 100.0 * tol else None
