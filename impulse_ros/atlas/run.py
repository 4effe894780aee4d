"""
The atlas on Dask: chunks of goals as tasks, each written as it lands, a killed run resumed.

:func:`run` submits one task per chunk (:func:`.goals.evaluate_chunk`) to a
``dask.distributed`` client, writes each answer to ``DIR/chunks/NNNNN.parquet`` as it comes
back (atomically: a killed run leaves whole chunks only) and, at the end, the whole table to
``DIR/atlas.parquet``, ordered by goal, with the run's settings in its metadata.  A run that
finds chunks of the same settings (``DIR/atlas.json`` holds their fingerprint) computes only
the missing ones; chunks of other settings are refused, never mixed.  Dask and pyarrow are
this tool's optional extras: nothing below the tools imports them.
"""
from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import sys
import time

from .goals import COLUMNS, evaluate_chunk, warm_up

__all__ = ['make_client', 'read_table', 'run']

TYPES = {'f': 'float64', 'i': 'int64', 's': 'string'}
MANIFEST = 'atlas.json'


def make_client(scheduler=None, workers=None):
    """
    Return a ``dask.distributed.Client``: of the cluster at ``scheduler`` (``tcp://host:port``).

    Without one, an embedded local cluster of ``workers`` processes (default: one per core),
    one thread each (the planning is pure Python: threads would share one interpreter lock).
    """
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler)
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                           processes=True, dashboard_address=None, worker_dashboard_address=None,
                           silence_logs=logging.ERROR)
    return Client(cluster)


def fingerprint(settings):
    """Return a short hash of the run's settings (values, start, goals, mc, seed, chunking)."""
    text = json.dumps(settings, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _claim(out_dir, settings):
    """Create ``out_dir`` for these settings, or check that what it holds is theirs."""
    os.makedirs(os.path.join(out_dir, 'chunks'), exist_ok=True)
    path, mark = os.path.join(out_dir, MANIFEST), fingerprint(settings)
    if os.path.exists(path):
        with open(path) as fh:
            held = json.load(fh).get('fingerprint')
        if held != mark:
            raise ValueError(f'{out_dir} holds an atlas of other settings (fingerprint {held}, '
                             f'this run {mark}): use another --out, or empty it')
        return mark
    with open(path + '.tmp', 'w') as fh:
        json.dump({'fingerprint': mark, 'settings': settings}, fh, indent=1, default=str)
    os.replace(path + '.tmp', path)
    return mark


def _chunk_path(out_dir, k):
    return os.path.join(out_dir, 'chunks', f'{k:05d}.parquet')


def _write(columns, path, metadata=None):
    """Write the columns ({name: list}) as Parquet, atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({name: pa.array(columns[name], type=TYPES[kind]) for name, kind in COLUMNS})
    if metadata:
        table = table.replace_schema_metadata({k: json.dumps(v, default=str)
                                               for k, v in metadata.items()})
    pq.write_table(table, path + '.tmp')
    os.replace(path + '.tmp', path)


def read_table(path):
    """Return the atlas at ``path`` as {name: list} (and its metadata as a dict)."""
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    meta = {k.decode(): json.loads(v) for k, v in (table.schema.metadata or {}).items()}
    return table.to_pydict(), meta


def run(client, values, start, chunked, out_dir, settings, mc=0, seed=0, log=sys.stderr):
    """
    Compute the chunks not yet written, then write ``DIR/atlas.parquet``; return its columns.

    ``chunked``: :func:`.goals.chunks` of the goals; ``settings``: what identifies the run
    (written to the manifest and the table's metadata).  The workers are warmed up first
    (:func:`.goals.warm_up`).  Prints a progress bar to ``log``.
    """
    from dask.distributed import as_completed

    mark = _claim(out_dir, settings)
    todo = [k for k in range(len(chunked)) if not os.path.exists(_chunk_path(out_dir, k))]
    goals = sum(len(c) for c in chunked)
    done = len(chunked) - len(todo)
    if todo:
        client.run(warm_up, values)   # every worker builds its tables once, all at once
    t0 = time.perf_counter()
    futures = {client.submit(evaluate_chunk, values, tuple(start),
                             [(i, tuple(g)) for i, g in chunked[k]], mc, seed,
                             key=f'atlas-{mark}-{k}', pure=False): k for k in todo}
    _progress(log, done, len(chunked), 0, 0.0, resumed=done)
    computed = 0
    for future in as_completed(futures):
        k = futures[future]
        _write(future.result(), _chunk_path(out_dir, k))
        done += 1
        computed += len(chunked[k])
        _progress(log, done, len(chunked), computed, time.perf_counter() - t0)
    columns = _combine(out_dir, len(chunked))
    _write(columns, os.path.join(out_dir, 'atlas.parquet'),
           {'settings': {k: v for k, v in settings.items() if k != 'goals'},
            'fingerprint': mark,
            'units': {'x_m': 'm', 'y_m': 'm', 'theta_rad': 'rad', 'striker_speed_mps': 'm/s',
                      'success': 'share of the Monte Carlo runs that reached the goal'}})
    assert len(columns['goal']) == goals
    return columns


def _combine(out_dir, n):
    """Read every chunk back and return the columns ordered by goal."""
    parts = [read_table(_chunk_path(out_dir, k))[0] for k in range(n)]
    columns = {name: [v for p in parts for v in p[name]] for name, _ in COLUMNS}
    order = sorted(range(len(columns['goal'])), key=columns['goal'].__getitem__)
    return {name: [col[i] for i in order] for name, col in columns.items()}


def _progress(log, done, total, computed, seconds, resumed=0, width=30):
    """Print one progress line (carriage return: a bar that fills in place)."""
    filled = int(width * done / max(total, 1))
    rate = computed / seconds if seconds > 0.0 else math.nan
    extra = f', {resumed} resumed from disk' if resumed else ''
    speed = f', {rate:.1f} goals/s' if math.isfinite(rate) else ''
    end = '\n' if done == total else ''
    print(f'\r[{"#" * filled}{"." * (width - filled)}] {done}/{total} chunks{extra}{speed}',
          end=end, file=log, flush=True)
