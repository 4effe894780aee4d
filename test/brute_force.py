"""Independent brute-force references: 2-D quadrature and point-mass sliding."""

import numpy as np


def support_points(obj, n_ring=720, n_radial=60):
    """Point masses (radii [m], angles, load fractions) discretising the support."""
    kind = obj.support.key[0]
    phi = (np.arange(n_ring) + 0.5) * 2 * np.pi / n_ring
    if kind == 'ring':
        r = np.full(n_ring, obj.support.radius * obj.radius)
        return r, phi, np.full(n_ring, 1.0 / n_ring)
    lo, hi = obj.support.nodes[0] * obj.radius, obj.support.nodes[-1] * obj.radius
    edges = np.linspace(lo, hi, n_radial + 1)
    rc = 0.5 * (edges[1:] + edges[:-1])
    area = np.diff(edges**2)
    rr, pp = np.meshgrid(rc, phi, indexing='ij')
    ww = np.repeat(area[:, None], n_ring, axis=1)
    return rr.ravel(), pp.ravel(), (ww / ww.sum()).ravel()


def friction_by_points(obj, v, omega, pts):
    """Net force along -v and torque against ω from unit slip directions of every point."""
    r, phi, w = pts
    ux = v - omega * r * np.sin(phi)
    uy = omega * r * np.cos(phi)
    norm = np.hypot(ux, uy)
    norm[norm == 0] = np.inf
    fx = np.sum(w * ux / norm)
    fy = np.sum(w * uy / norm)
    tz = np.sum(w * r * (np.cos(phi) * uy - np.sin(phi) * ux) / norm)
    return fx, fy, tz


def slide_by_points(obj, v0, omega0, pts, steps=3000):
    """
    Full planar state (x, y, θ, vx, vy, ω) integrated with point-mass friction.

    Fixed-step RK4 (robust where a contact point's slip velocity passes through
    zero), stopped when the speed has fallen to 1 % of its initial value; the
    remaining distance is the pure-slide/spin tail ≤ 1e-4 of the total.
    """
    r0, phi0, w = pts
    mg = obj.friction * obj.gravity
    lam0 = np.hypot(v0, obj.radius * omega0)

    def rhs(s):
        x, y, th, vx, vy, om = s
        ang = phi0 + th
        px, py = r0 * np.cos(ang), r0 * np.sin(ang)
        ux, uy = vx - om * py, vy + om * px
        n = np.hypot(ux, uy)
        n = np.where(n > 0, n, np.inf)
        fx = -mg * np.sum(w * ux / n)
        fy = -mg * np.sum(w * uy / n)
        tz = -mg * obj.mass * np.sum(w * (px * uy - py * ux) / n) / obj.inertia
        return np.array([vx, vy, om, fx, fy, tz])

    dt = lam0 / mg / steps
    s = np.array([0.0, 0.0, 0.0, v0, 0.0, omega0])
    while np.hypot(s[3], s[4]) + obj.radius * abs(s[5]) > 1e-2 * lam0:
        k1 = rhs(s)
        k2 = rhs(s + 0.5 * dt * k1)
        k3 = rhs(s + 0.5 * dt * k2)
        k4 = rhs(s + dt * k3)
        s = s + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    # Tail: finish with the exact tail of the rotationally symmetric model.
    v = np.hypot(s[3], s[4])
    tail_x, tail_th = obj.slide(v, s[5])
    heading = np.arctan2(s[4], s[3])
    s[0] += tail_x * np.cos(heading)
    s[1] += tail_x * np.sin(heading)
    s[2] += tail_th
    return s
