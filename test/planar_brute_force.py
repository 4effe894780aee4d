"""
Independent brute-force references for the planar (non-symmetric) mechanics tests.

Nothing here imports impulse_ros: support regions are midpoint grids over axis-aligned
rectangles, the wrench is a plain sum over grid points, and slides integrate the physical
body-frame equations M (dv/dt + ω ẑ × v) = F, I dω/dt = τ with a stiff solver and a
regularised slip direction u / √(|u|² + δ²) (which converges to stick as δ → 0).
SI units, radians, body frame with the centre of mass at the origin.
"""
import math

import numpy as np
from scipy.integrate import solve_ivp


def rectangle_grid(rects, n_per_m):
    """Midpoint grid points (m, 2) and equal-area weights (sum 1) over disjoint rectangles."""
    pts, wts = [], []
    for x0, y0, x1, y1 in rects:
        nx = max(2, int(round((x1 - x0) * n_per_m)))
        ny = max(2, int(round((y1 - y0) * n_per_m)))
        xs = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
        ys = y0 + (np.arange(ny) + 0.5) * (y1 - y0) / ny
        gx, gy = np.meshgrid(xs, ys, indexing='ij')
        pts.append(np.column_stack([gx.ravel(), gy.ravel()]))
        wts.append(np.full(nx * ny, (x1 - x0) * (y1 - y0) / (nx * ny)))
    p, w = np.concatenate(pts), np.concatenate(wts)
    return p, w / w.sum()


def grid_wrench(pts, wts, vx, vy, omega, reg=0.0):
    """(fx, fy, τ) per unit μMg: −Σ w û and −Σ w r × û over the grid points."""
    ux = vx - omega * pts[:, 1]
    uy = vy + omega * pts[:, 0]
    n = np.sqrt(ux * ux + uy * uy + reg * reg)
    n[n == 0.0] = np.inf
    ex, ey = ux / n, uy / n
    return (-np.sum(wts * ex), -np.sum(wts * ey),
            -np.sum(wts * (pts[:, 0] * ey - pts[:, 1] * ex)))


def brute_slide(pts, wts, mass, inertia, mu, g, vx, vy, omega, reg=1e-6, rtol=1e-10):
    """Rest pose (x, y, θ) from a regularised stiff (Radau) integration of the full dynamics."""
    mug = mu * g

    def rhs(t, s):
        _, _, th, u, v, w = s
        fx, fy, tz = grid_wrench(pts, wts, u, v, w, reg)
        c, sn = math.cos(th), math.sin(th)
        return [c * u - sn * v, sn * u + c * v, w,
                mug * fx + w * v, mug * fy - w * u, mass * mug * tz / inertia]

    rho = math.sqrt(inertia / mass)
    lam0 = math.sqrt(vx * vx + vy * vy + (rho * omega) ** 2)

    def rest(t, s):
        return math.sqrt(s[3] ** 2 + s[4] ** 2 + (rho * s[5]) ** 2) - 1e-9 * lam0
    rest.terminal = True
    t_end = 4.0 * lam0 / mug
    sol = solve_ivp(rhs, (0.0, t_end), [0, 0, 0, vx, vy, omega], method='Radau',
                    rtol=rtol, atol=1e-13 * max(lam0, 1.0), events=rest)
    return tuple(sol.y[:3, -1])


def barbell_support(length, q):
    """Points and weights of the point-mass barbell (q at +x, at (1 − q) L)."""
    return np.array([[-q * length, 0.0], [(1 - q) * length, 0.0]]), np.array([1 - q, q])


def strike_in_body_frame(pose, strike):
    """Express a world strike on an object at ``pose`` as body (contact, normal, velocity)."""
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    dx, dy = strike.contact[0] - pose.x, strike.contact[1] - pose.y
    vx, vy = strike.velocity
    a = strike.heading - pose.theta
    return ((c * dx + s * dy, -s * dx + c * dy), (math.cos(a), math.sin(a)),
            (c * vx + s * vy, -s * vx + c * vy))
