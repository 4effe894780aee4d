"""
The atlas's figures: verdict maps per orientation slice, strikes needed, success, shares.

Each takes the atlas's columns ({name: list}, :mod:`.goals`) and writes one 800 × 600 px PNG
into a folder; the table's cushions and neighbours are drawn where the scene has them.
"""
from __future__ import annotations

import math
import os

import numpy as np

__all__ = ['draw_all', 'reachable_sets', 'SINGLE', 'MULTI']

#: Verdict categories, worst first, with their colours.
SINGLE = (('no', '#b2182b'), ('maybe (b)', '#ef8a62'), ('maybe (a)', '#fddbc7'),
          ('yes', '#1a9850'))
MULTI = (('no', '#b2182b'), ('maybe', '#ef8a62'), ('eventually', '#91cf60'), ('yes', '#1a9850'))
SIZE = (8, 6)     #: inches at 100 dpi: 800 × 600 px


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def single_label(single, case):
    """Return the single-strike category of a row: 'no', 'maybe (a)', 'maybe (b)' or 'yes'."""
    return f'maybe ({case})' if single == 'maybe' and case else single


def _cells(columns):
    """Return the grid's xs, ys, yaws and the index of each row in (yaw, y, x)."""
    xs = sorted(set(columns['x_m']))
    ys = sorted(set(columns['y_m']))
    yaws = sorted(set(columns['theta_rad']))
    at = {(t, y, x): i for i, (x, y, t) in
          enumerate(zip(columns['x_m'], columns['y_m'], columns['theta_rad']))}
    return xs, ys, yaws, at


def _image(cells, value, yaw):
    xs, ys, _, at = cells
    img = np.full((len(ys), len(xs)), np.nan)
    for r, y in enumerate(ys):
        for c, x in enumerate(xs):
            i = at.get((yaw, y, x))
            if i is not None:
                img[r, c] = value(i)
    return img, (xs[0], xs[-1], ys[0], ys[-1])


def _extent(box, step):
    x0, x1, y0, y1 = box
    return (x0 - 0.5 * step, x1 + 0.5 * step, y0 - 0.5 * step, y1 + 0.5 * step)


def _step(values):
    v = sorted(set(values))
    return min(np.diff(v)) if len(v) > 1 else 0.05


def _scene(ax, world):
    if world is None:
        return
    if world.table is not None:
        x0, y0, x1, y1 = world.table.bounds
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color='saddlebrown', lw=2)
    for name, (body, pose) in (world.neighbours or {}).items():
        pts = np.array([pose.apply(p) for p in body.outline(48)])
        ax.fill(pts[:, 0], pts[:, 1], color='0.4', zorder=3)
        ax.annotate(name, (pose.x, pose.y), color='w', ha='center', va='center', fontsize=6,
                    zorder=4)


def verdict_maps(out_dir, columns, world, kind):
    """Draw the ``kind`` ('single' | 'multi') verdict of every goal, one panel per yaw."""
    plt = _plt()
    cats = SINGLE if kind == 'single' else MULTI
    code = {name: k for k, (name, _) in enumerate(cats)}
    labels = ([single_label(s, c) for s, c in zip(columns['single'], columns['single_case'])]
              if kind == 'single' else columns['multi'])
    cells = _cells(columns)
    yaws = cells[2]
    n = len(yaws)
    cols = math.ceil(math.sqrt(n))
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=SIZE, squeeze=False, constrained_layout=True)
    from matplotlib.colors import BoundaryNorm, ListedColormap
    cmap = ListedColormap([c for _, c in cats])
    norm = BoundaryNorm(np.arange(len(cats) + 1) - 0.5, len(cats))
    step = _step(columns['x_m'])
    for ax, yaw in zip(axes.flat, yaws):
        img, box = _image(cells, lambda i: code.get(labels[i], 0), yaw)
        ax.imshow(img, origin='lower', extent=_extent(box, step), cmap=cmap, norm=norm,
                  interpolation='nearest')
        _scene(ax, world)
        ax.set_title(f'θ = {yaw:+.2f} rad', fontsize=7)
        ax.tick_params(labelsize=5)
        ax.set_aspect('equal')
    for ax in list(axes.flat)[n:]:
        ax.axis('off')
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for _, c in cats]
    fig.legend(handles, [name for name, _ in cats], loc='lower right', fontsize=7, ncol=len(cats))
    fig.suptitle(('one strike' if kind == 'single' else 'several strikes')
                 + ': performable? (paper §5.4), x [m] → y [m] ↑', fontsize=9)
    return _save(fig, out_dir, f'verdict_{kind}.png')


def worst_map(out_dir, columns, world, name, title, label, worst=max):
    """Draw, per position, the worst over the yaws of column ``name``."""
    plt = _plt()
    xs, ys, yaws, at = _cells(columns)
    img = np.full((len(ys), len(xs)), np.nan)
    for r, y in enumerate(ys):
        for c, x in enumerate(xs):
            vals = [columns[name][at[(t, y, x)]] for t in yaws if (t, y, x) in at]
            vals = [v for v in vals if not (isinstance(v, float) and math.isnan(v))]
            if vals:
                img[r, c] = worst(vals)
    fig, ax = plt.subplots(figsize=SIZE, constrained_layout=True)
    im = ax.imshow(img, origin='lower', interpolation='nearest', cmap='viridis',
                   extent=_extent((xs[0], xs[-1], ys[0], ys[-1]), _step(xs)))
    _scene(ax, world)
    fig.colorbar(im, ax=ax, label=label)
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_title(title)
    return _save(fig, out_dir, f'{name}.png')


def shares(out_dir, columns):
    """Draw the share of the goals per verdict, one strike and several."""
    plt = _plt()
    n = len(columns['goal'])
    single = [single_label(s, c) for s, c in zip(columns['single'], columns['single_case'])]
    fig, ax = plt.subplots(figsize=SIZE, constrained_layout=True)
    for row, (cats, labels, title) in enumerate(((SINGLE, single, 'one strike'),
                                                 (MULTI, columns['multi'], 'several'))):
        left = 0.0
        for name, colour in cats:
            share = sum(v == name for v in labels) / n
            ax.barh(row, share, left=left, color=colour, edgecolor='k')
            if share > 0.04:
                ax.text(left + share / 2, row, f'{name}\n{share:.0%}', ha='center',
                        va='center', fontsize=8)
            left += share
        ax.text(-0.01, row, title, ha='right', va='center')
    ax.set_xlim(0, 1)
    ax.set_yticks([])
    ax.set_xlabel(f'share of the {n} goals')
    ax.set_title('how much of the table is performable')
    return _save(fig, out_dir, 'shares.png')


def reachable_sets(out_dir, rows, worlds, start, modes):
    """
    Draw which goals one strike reaches, per mode (rows) and per striker's reach (columns).

    ``rows`` the study's rows (:mod:`.reachable`), ``worlds`` {label: (World, title)} in
    column order, ``start`` the object's start pose, ``modes`` the row order; a goal is a
    cell of the grid, green where the mode reaches it, grey where not; the reach shaded.
    """
    from matplotlib.colors import ListedColormap
    from .reachable import reached
    plt = _plt()
    xs = sorted({r['x_m'] for r in rows})
    ys = sorted({r['y_m'] for r in rows})
    box = _extent((xs[0], xs[-1], ys[0], ys[-1]), _step(xs))
    fig, axes = plt.subplots(len(modes), len(worlds), figsize=SIZE, squeeze=False,
                             constrained_layout=True)
    cmap = ListedColormap(['#d9d9d9', '#1a9850'])
    for j, (label, (world, title)) in enumerate(worlds.items()):
        for i, mode in enumerate(modes):
            ax = axes[i, j]
            img = np.full((len(ys), len(xs)), np.nan)
            for r in rows:
                img[ys.index(r['y_m']), xs.index(r['x_m'])] = float(reached(r, label, mode))
            ax.imshow(img, origin='lower', cmap=cmap, vmin=0, vmax=1, interpolation='nearest',
                      extent=box)
            if world.reach is not None:
                pts = np.array(list(world.reach) + [world.reach[0]])
                ax.fill(pts[:, 0], pts[:, 1], color='tab:blue', alpha=0.2, zorder=2)
            _scene(ax, world)
            ax.plot(start.x, start.y, 'o', ms=4, color='tab:red', zorder=5)
            ax.set_title(f'{title}, {mode}: {np.nanmean(img):.0%} of the goals', fontsize=7)
            ax.tick_params(labelsize=5)
            ax.set_aspect('equal')
    fig.suptitle(f"goals one strike reaches ({len(rows)} goals, at the start's yaw); red: "
                 "the object; blue: the striker's reach", fontsize=8)
    return _save(fig, out_dir, 'reachable_sets.png')


def _save(fig, out_dir, name):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=100)
    _plt().close(fig)
    return path


def draw_all(out_dir, columns, world=None):
    """Draw every figure of the atlas; return their paths."""
    paths = [verdict_maps(out_dir, columns, world, 'single'),
             verdict_maps(out_dir, columns, world, 'multi'),
             worst_map(out_dir, columns, world, 'strikes', 'strikes planned (most over the yaws)',
                       'strikes'),
             shares(out_dir, columns)]
    if any(not math.isnan(v) for v in columns['success']):
        paths.append(worst_map(out_dir, columns, world, 'success',
                               'Monte Carlo success (least over the yaws)', 'success rate',
                               worst=min))
    return paths
