import math

from brute_force import friction_by_points, support_points
from impulse_ros.mechanics import Annulus, Disc, RadialProfile, Ring, ring_factors
from impulse_ros.mechanics.symmetric.support import disc_factors
import numpy as np
import pytest
from scipy import integrate


def ring_direct(e, n=400000):
    phi = (np.arange(n) + 0.5) * 2 * np.pi / n
    s = np.sin(phi)
    den = np.sqrt(1 + e * e - 2 * e * s)
    return np.mean((1 - e * s) / den), np.mean((e - s) / den)


@pytest.mark.parametrize('e', [0.0, 1e-9, 0.2, 0.7, 0.95, 1.3, 3.0, 50.0])
def test_ring_factors_match_direct_average(e):
    f, t = ring_factors(1.0, e)
    fd, td = ring_direct(e)
    assert f == pytest.approx(fd, abs=1e-9)
    assert t == pytest.approx(td, abs=1e-9)


def test_ring_factors_notes_closed_form_away_from_singularity():
    from scipy.special import ellipe, ellipk

    for e in (0.3, 0.8, 1.6):
        m = 4 * e / (1 + e) ** 2
        f = ((1 - e) * ellipk(m) + (1 + e) * ellipe(m)) / math.pi
        t = ((e - 1) * ellipk(m) + (1 + e) * ellipe(m)) / (math.pi * e)
        assert ring_factors(1.0, e)[0] == pytest.approx(f, rel=1e-13)
        assert ring_factors(1.0, e)[1] == pytest.approx(t, rel=1e-13)


@pytest.mark.parametrize('e', [1 - 1e-12, 1.0, 1 + 1e-12])
def test_ring_singularity_is_finite_and_continuous(e):
    f, t = ring_factors(1.0, e)
    assert np.isfinite(f) and np.isfinite(t)
    assert f == pytest.approx(2 / math.pi, abs=1e-10)
    assert t == pytest.approx(2 / math.pi, abs=1e-10)


def test_ring_limits_exact():
    f0, t0 = ring_factors(1.0, 0.0)
    assert (f0, t0) == (1.0, 0.0)
    finf, tinf = ring_factors(0.0, 1.0)
    assert (finf, tinf) == (0.0, 1.0)
    # Small-ratio asymptotics t ≈ e/2, f ≈ 1 − e²/4, and the mirror f(e) = t(1/e).
    e = 1e-7
    assert ring_factors(1.0, e)[1] == pytest.approx(e / 2, rel=1e-12)
    assert ring_factors(1.0, e)[0] == pytest.approx(1 - e * e / 4, rel=1e-15)
    assert ring_factors(e, 1.0)[0] == pytest.approx(e / 2, rel=1e-12)


@pytest.mark.parametrize(
    'support',
    [Disc(), Annulus(0.4), Ring(1.0), RadialProfile([0, 0.5, 1.0], [2.0, 1.0, 0.2])],
    ids=['disc', 'annulus', 'ring', 'profile'],
)
def test_support_against_brute_force_quadrature(support):
    class Obj:
        radius = 1.0

    Obj.support = support
    pts = support_points(Obj, n_ring=2000, n_radial=400)
    if isinstance(support, RadialProfile):
        # load density p(r) r on a fine radial grid, by direct 2-D midpoint quadrature
        edges = np.linspace(0, 1, 801)
        rc = 0.5 * (edges[1:] + edges[:-1])
        p = np.interp(rc, [0, 0.5, 1.0], [2.0, 1.0, 0.2])
        phi = (np.arange(1000) + 0.5) * 2 * np.pi / 1000
        rr, pp = np.meshgrid(rc, phi, indexing='ij')
        ww = (p * rc * np.diff(edges))[:, None] * np.ones_like(pp)
        pts = (rr.ravel(), pp.ravel(), (ww / ww.sum()).ravel())
    for beta in (0.05, 0.5, math.pi / 4, 1.0, 1.5):
        phi_q, tau_q = support.force_torque(beta)
        fx, fy, tz = friction_by_points(Obj, math.cos(beta), math.sin(beta), pts)
        assert abs(fy) < 1e-9  # rotational symmetry: force parallel to v
        assert phi_q == pytest.approx(fx, abs=2e-5)
        assert tau_q == pytest.approx(tz, abs=2e-5)


def test_disc_quadrature_matches_adaptive_quad():
    d = Disc()
    for beta in (0.2, math.pi / 4, 1.1):
        c, s = math.cos(beta), math.sin(beta)
        pts = [c / s] if c / s < 1 else None
        fq = integrate.quad(
            lambda r: 2 * r * ring_factors(c, r * s)[0], 0, 1, points=pts, epsabs=1e-14, limit=200
        )[0]
        tq = integrate.quad(
            lambda r: 2 * r * r * ring_factors(c, r * s)[1],
            0,
            1,
            points=pts,
            epsabs=1e-14,
            limit=200,
        )[0]
        phi, tau = d.force_torque(beta)
        assert phi == pytest.approx(fq, abs=1e-12)
        assert tau == pytest.approx(tq, abs=1e-12)


@pytest.mark.parametrize('inner', [0.0, 0.4, 0.95])
def test_disc_closed_form_matches_the_radial_integrals(inner):
    # The same uniform load as a tabulated profile goes through the ring-factor integrals.
    beta = np.concatenate([np.linspace(0.0, math.pi / 2, 4001),
                           math.pi / 4 + np.array([-1e-12, 0.0, 1e-12]), [1e-9, 1.5707963]])
    closed = Annulus(inner) if inner else Disc()
    phi, tau = closed.force_torque(beta)
    phi_r, tau_r = RadialProfile([inner, 1.0], [1.0, 1.0]).force_torque(beta)
    assert np.max(np.abs(phi - phi_r)) < 2e-14 and np.max(np.abs(tau - tau_r)) < 2e-14


@pytest.mark.parametrize('factors', [disc_factors, ring_factors], ids=['disc', 'ring'])
def test_factors_depend_on_the_speed_ratio_alone(factors):
    # Speeds near overflow or subnormal: (a − b)(a + b)/a² overflowed or underflowed.
    ref = np.array(factors(1.7, 1.0) + factors(1.0, 2.0))
    for scale in (1e-310 / 1.7, 1e160, 1e308 / 1.7):
        got = np.array(factors(1.7 * scale, scale) + factors(scale, 2.0 * scale))
        assert np.allclose(got, ref, rtol=1e-14, atol=0.0)
    assert factors(0.0, 0.0) == (1.0, 0.0)      # at rest: as a pure slide, for both


def test_disc_factors_limits_and_branch_joins():
    assert disc_factors(1.0, 0.0) == (1.0, 0.0)
    f, t = disc_factors(0.0, 1.0)
    assert f == 0.0 and t == pytest.approx(2 / 3, rel=1e-15)
    f, t = disc_factors(1.0, 1.0)           # ICR on the rim
    assert f == pytest.approx(8 / (3 * math.pi), rel=1e-15)
    assert t == pytest.approx(8 / (9 * math.pi), rel=1e-15)
    # Near pure slide τ ≈ R ω/(4 v); near pure spin φ ≈ v/(R ω) (the brackets' series).
    assert disc_factors(1.0, 1e-8)[1] == pytest.approx(0.25e-8, rel=1e-12)
    assert disc_factors(1e-8, 1.0)[0] == pytest.approx(1e-8, rel=1e-12)
    # Series and elliptic forms meet at parameter 1/4 (ICR at R/2 and 2R).
    for a, b in ((0.5, 1.0), (1.0, 0.5)):
        lo = np.array(disc_factors(a * (1 - 1e-15), b))
        hi = np.array(disc_factors(a * (1 + 1e-15), b))
        assert np.max(np.abs(lo - hi)) < 1e-14


@pytest.mark.parametrize(
    'support', [Disc(), Annulus(0.5), Ring(1.0)], ids=['disc', 'annulus', 'ring']
)
def test_force_decreasing_torque_increasing(support):
    beta = np.linspace(0, math.pi / 2, 400)
    phi, tau = support.force_torque(beta)
    assert np.all(np.diff(phi) < 0) and np.all(np.diff(tau) > 0)  # §3.3 (Mason)
    assert phi[0] == pytest.approx(1.0) and tau[0] == pytest.approx(0.0, abs=1e-15)
    assert tau[-1] == pytest.approx(support.moment(1), rel=1e-12)  # pure spin: mean radius


def test_profile_validation():
    for radii, press in (
        ([0.5, 0.2], [1, 1]),
        ([0, 1.2], [1, 1]),
        ([0, 1], [-1, 1]),
        ([0, 1], [0, 0]),
        ([0, float('nan')], [1, 1]),
        ([0.3], [1]),
    ):
        with pytest.raises(ValueError, match='support profile'):
            RadialProfile(radii, press)


def test_supports_narrower_than_their_sums_resolve_are_refused():
    # A band of load 1e-8 R wide was 360 % off (its segment sums cancel like (1e-8/width)²),
    # and an annulus 1e-14 R wide was its hole's difference to the disc at rounding.
    with pytest.raises(ValueError, match='at least 0.001 of the radius apart'):
        RadialProfile([0.0, 1.0 - 1e-4, 1.0], [0.0, 0.0, 1.0])
    RadialProfile([0.0, 1.0 - 1e-3, 1.0], [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match='inner must be in'):
        Annulus(1.0 - 1e-9)
    thin = Annulus(1.0 - 1e-6).force_torque(1.0)     # within 1e-9 of the ring it tends to
    assert np.allclose(thin, Ring(1.0).force_torque(1.0), rtol=0.0, atol=1e-6)


def _profile(n, seed):
    rng = np.random.default_rng(seed)
    return np.linspace(0.0, 1.0, n), rng.uniform(0.0, 1.0, n)


def _radial_quad(radii, pressures, beta):
    """Brute force: adaptive quadrature of the ring factors over r, split at every sample."""
    c, s = math.cos(beta), math.sin(beta)
    cuts = sorted(set(radii) | ({c / s} if s > 0 and c / s < 1 else set()))

    def w(r):
        return np.interp(r, radii, pressures) * r

    phi = tau = norm = 0.0
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        kw = {'epsabs': 1e-15, 'epsrel': 1e-13, 'limit': 200}
        phi += integrate.quad(lambda r: w(r) * ring_factors(c, r * s)[0], lo, hi, **kw)[0]
        tau += integrate.quad(lambda r: w(r) * r * ring_factors(c, r * s)[1], lo, hi, **kw)[0]
        norm += integrate.quad(w, lo, hi, **kw)[0]
    return phi / norm, tau / norm


@pytest.mark.parametrize('beta', [0.0, 1e-6, 0.3, math.pi / 4, 1.0, 1.4, math.pi / 2 - 1e-7])
def test_forty_sample_profile_factors_match_brute_force(beta):
    radii, pressures = _profile(40, 1)
    prof = RadialProfile(radii, pressures)
    phi, tau = prof.force_torque(beta)
    phi_q, tau_q = _radial_quad(radii, pressures, beta)
    assert phi == pytest.approx(phi_q, abs=1e-12, rel=1e-12)
    assert tau == pytest.approx(tau_q, abs=1e-12, rel=1e-12)


def test_only_genuine_singular_points_are_breakpoints():
    assert Disc().breakpoints == (math.pi / 4,) and Disc().kinks == ()
    assert len(Annulus(0.5).breakpoints) == 2
    # Collinear samples: the middle one is no singular point at all.
    flat = RadialProfile([0.0, 0.5, 1.0], [2.0, 1.5, 1.0])
    assert flat.kinks == () and flat.breakpoints == (math.pi / 4,)
    # A bend is a kink (C², not C³): graded, not a breakpoint; an edge with p = 0 too.
    bent = RadialProfile([0.2, 0.5, 1.0], [0.0, 1.0, 1.0])
    assert bent.breakpoints == (math.pi / 4,)
    assert bent.kinks == pytest.approx((math.atan2(1, 0.2), math.atan2(1, 0.5)))
