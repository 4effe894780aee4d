"""
Routh's impact process on planar objects against an independent small-step integration.

The reference knows nothing of slip, stick and reversal phases: it advances the normal impulse
P_n in small steps and at each step takes the tangential impulse that Coulomb's law allows
(|dP_t| ≤ μ_s dP_n) bringing the tangential relative velocity closest to zero (maximal
dissipation).  Compression ends where the normal relative velocity g_n reaches zero and
Poisson's hypothesis ends the impact at P_n = (1 + e) P_n,compression.  Between events the
process is linear, so steps that would change the friction state (slipping either way or
sticking: a stick or a reversal) or the sign of g_n (the end of compression) are halved until
they are tiny: the reference is exact to ~1e-11 of the
impulse, independently of Routh's analytic phases.
"""
import math

from impulse_ros.mechanics.planar.impact import planar_impact
from impulse_ros.mechanics.planar.object import PlanarObject
from impulse_ros.mechanics.striker import InfeasibleStrike, Striker
import numpy as np
import pytest

N_STRIKES = 3000
BASE_STEPS = 400        # steps across the compression impulse of a frictionless contact
TINY = 1e-12            # the smallest step, relative to that impulse


def small_step_impulse(kmat, g0, mu, e):
    """
    (P_n, P_t) of vectorised small-step Coulomb integrations (see module docstring).

    ``kmat`` (m, 2, 2) contact matrices in (n, t), ``g0`` (m, 2) striker-minus-contact
    velocities, ``mu`` and ``e`` (m,).  Returns the impulses (m, 2) and the step count.
    """
    m = len(g0)
    knn, knt, ktt = kmat[:, 0, 0], kmat[:, 0, 1], kmat[:, 1, 1]
    scale = g0[:, 0] / knn              # compression impulse without friction
    h = scale / BASE_STEPS
    pn, pt = np.zeros(m), np.zeros(m)
    gn, gt = g0[:, 0].copy(), g0[:, 1].copy()
    end = np.full(m, np.inf)            # P_n at the end of restitution, once known
    live = np.ones(m, dtype=bool)
    # Friction state of the last step: ±1 slipping, 0 sticking; at the start, a slip the way
    # of g_t, else unknown (2: the first step decides, the law being homogeneous in h).
    prev = np.where(gt > 0.0, 1, np.where(gt < 0.0, -1, 2))
    for it in range(200000):
        if not live.any():
            return np.column_stack([pn, pt]), it
        hs = np.where(live, np.minimum(h, end - pn), 0.0)
        want = (gt - knt * hs) / ktt            # dP_t that zeroes g_t after the step
        cap = mu * hs
        dpt = np.clip(want, -cap, cap)
        gt1 = gt - knt * hs - ktt * dpt
        gn1 = gn - knn * hs - knt * dpt
        state = np.where(want > cap, 1, np.where(want < -cap, -1, 0))
        switch = (prev != 2) & (state != prev)
        over = np.isinf(end) & (gn1 < 0.0)
        shrink = live & (switch | over) & (hs > TINY * scale)
        if shrink.any():
            h = np.where(shrink, 0.5 * hs, h)
            continue
        prev = np.where(live, state, prev)
        pn += hs
        pt += dpt
        gn, gt = np.where(live, gn1, gn), np.where(live, gt1, gt)
        done_c = live & np.isinf(end) & (gn <= 0.0)
        end = np.where(done_c, (1.0 + e) * pn, end)
        live &= ~(pn >= end * (1.0 - 1e-15))
        h = np.where(live, np.minimum(2.0 * h, scale / BASE_STEPS), h)
    raise AssertionError('small-step integration did not finish')


def _strikes(seed):
    """Random strikes: (object, contact, inward normal, striker velocity, μ_s, e)."""
    rng = np.random.default_rng(seed)
    objs = [PlanarObject.barbell(0.17, 0.12, q, end_radius=r)
            for q in (0.1, 0.3, 0.5, 0.9) for r in (0.01, 0.038)]
    for w, hgt in ((0.12, 0.04), (0.2, 0.01), (0.05, 0.05)):
        objs.append(PlanarObject.polygon([(-w / 2, -hgt / 2), (w / 2, -hgt / 2),
                                          (w / 2, hgt / 2), (-w / 2, hgt / 2)], 0.2))
    out = []
    for k in range(N_STRIKES):
        obj = objs[k % len(objs)]
        if obj.kind == 'polygon':
            v = obj.vertices
            j = int(rng.integers(len(v)))
            a, b = v[j], v[(j + 1) % len(v)]
            c = a + rng.uniform(0.02, 0.98) * (b - a)
            n = np.array([-(b - a)[1], (b - a)[0]]) / math.hypot(*(b - a))
        else:
            beta = rng.uniform(0.0, 2.0 * math.pi)
            u = np.array([math.cos(beta), math.sin(beta)])
            c = obj.points[int(rng.integers(2))] + obj.end_radius * u
            n = -u
        t = np.array([-n[1], n[0]])
        kind = k % 4
        if kind == 0:           # near head-on, either side by ~1e-9 rad
            phi = rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-10.0, -7.0)
        else:
            phi = rng.uniform(-1.5, 1.5)
        vel = rng.uniform(0.2, 3.0) * (math.cos(phi) * n + math.sin(phi) * t)
        mu = 0.0 if k % 17 == 0 else float(rng.choice([rng.uniform(0.0, 2.0), 1.0, 0.6]))
        e = float(rng.uniform(0.0, 1.0))
        out.append((obj, c, n, vel, mu, e))
    return out


@pytest.mark.parametrize('seed', [15, 2026])
@pytest.mark.slow
def test_routh_matches_small_step_integration(seed):
    strikes = _strikes(seed)
    kmat, g0, mus, es, got, jams = [], [], [], [], [], 0
    for obj, c, n, vel, mu, e in strikes:
        t = np.array([-n[1], n[0]])
        zc = np.array([-c[1], c[0]])
        k_xy = np.eye(2) / obj.mass + np.outer(zc, zc) / obj.inertia
        basis = np.array([n, t])
        kmat.append(basis @ k_xy @ basis.T)
        g0.append([vel @ n, vel @ t])
        mus.append(mu)
        es.append(e)
        try:
            got.append(planar_impact(obj, Striker(mu, e, 10.0), c, n, vel))
        except InfeasibleStrike:
            jams += 1
            got.append(None)
    ref, _ = small_step_impulse(np.array(kmat), np.array(g0), np.array(mus), np.array(es))
    assert np.all(np.isfinite(ref))
    assert jams == 0, f'{jams} of {len(strikes)} strikes jam, each with a finite impulse'
    worst_p = worst_tw = 0.0
    for (obj, c, n, vel, mu, e), r, hit in zip(strikes, ref, got):
        t = np.array([-n[1], n[0]])
        scale = math.hypot(*r)
        worst_p = max(worst_p, math.hypot(hit[3][0] - r[0], hit[3][1] - r[1]) / scale)
        p = r[0] * n + r[1] * t
        tw = np.array([p[0] / obj.mass, p[1] / obj.mass,
                       (c[0] * p[1] - c[1] * p[0]) / obj.inertia])
        big = max(math.hypot(tw[0], tw[1]), obj.rho * abs(tw[2]))
        err = np.array(hit[:3]) - tw
        worst_tw = max(worst_tw, math.hypot(err[0], err[1], obj.rho * err[2]) / big)
    assert worst_p < 1e-9 and worst_tw < 1e-9, (worst_p, worst_tw)


def test_head_on_is_continuous_across_the_normal():
    # Issue 15: a slender barbell struck 1e-9 rad either side of head-on, μ_s = 1.
    bar = PlanarObject.barbell(0.17, 0.12, 0.1, end_radius=0.038)
    st = Striker(1.0, 0.5, 3.0)
    c = bar.points[1] + bar.end_radius * np.array([0.6, 0.8])
    n = -np.array([0.6, 0.8])
    t = np.array([-n[1], n[0]])
    out = [planar_impact(bar, st, c, n, math.cos(a) * n + math.sin(a) * t)
           for a in (-1e-9, 0.0, 1e-9)]
    for o in out[::2]:
        assert o[3] == pytest.approx(out[1][3], rel=1e-7, abs=1e-12)
        assert o[:3] == pytest.approx(out[1][:3], rel=1e-7, abs=1e-12)
