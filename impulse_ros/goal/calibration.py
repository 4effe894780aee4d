"""
The calibration file: what was learnt about the table, kept across runs.

JSON with the estimator's state (:meth:`TableEstimator.to_dict`), the values
and sigmas for people, and what it calibrates (``calibrates``: the object's
parameters and the nominal surface and striker it was learnt against, and the configured
contacts its learnt contacts started from: a file for other contacts loads without them).  Written
atomically (a temporary file in the same directory, then ``os.replace``), so a
crash mid-write leaves the old file.  Loading checks every value (finite, in
range, σ above a floor: :meth:`TableEstimator.load_dict`) and that the file is
for this object, surface and striker; anything else (a device or a pipe too, never
read) is ignored with one line.
"""
from __future__ import annotations

import errno
import json
import math
import os
import stat
import tempfile

__all__ = ['load_calibration', 'save_calibration', 'MAX_BYTES']

#: [characters] longest calibration file read (one is a few thousand; /dev/zero never ends)
MAX_BYTES = 1 << 24
SAME_VALUE = 1e-9   #: relative difference below which two calibrated-for values agree
#: what the learnt contacts were learnt against: a file for other ones keeps its table
CONTACT_KEYS = ('table.restitution', 'table.friction', 'scene.restitution', 'scene.friction')


def load_calibration(path, estimator, subject=None):
    """
    Load ``path`` into ``estimator``; return one line saying what happened.

    ``subject`` (a dict of parameter name → value) is what the file must calibrate;
    a file made for something else, or that does not say, is ignored.  A missing,
    unreadable, corrupt or out-of-range file leaves the estimator as it was (the
    configured values) and says why; it never raises.
    """
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            return (f'calibration file {path} is not a regular file (a device, a pipe or a '
                    'folder); using the configured values')
        with open(path, encoding='utf-8') as fh:
            text = fh.read(MAX_BYTES + 1)
        if len(text) > MAX_BYTES:
            return (f'calibration file {path} is longer than {MAX_BYTES} characters, so no '
                    'calibration; using the configured values')
        data = json.loads(text, parse_constant=_no_constant)
        state, note = data['state'], ''
        if subject is not None:
            table = {k: v for k, v in subject.items() if k not in CONTACT_KEYS}
            other = _difference(data.get('calibrates'), table)
            if other:
                return (f'calibration file {path} is for another setup ({other}); '
                        'using the configured values')
            contacts = {k: v for k, v in subject.items() if k in CONTACT_KEYS}
            other = _difference(data.get('calibrates'), contacts)
            if isinstance(state, dict) and 'contacts' in state and other:
                state = {k: v for k, v in state.items() if k != 'contacts'}
                note = f'; its contacts were learnt for others ({other}), not loaded'
        estimator.load_dict(state)
    except FileNotFoundError:
        return f'no calibration file {path} yet; starting from the configured values'
    except OSError as exc:
        return f'cannot read calibration file {path} ({exc.strerror}); using the configured values'
    except Exception as exc:  # noqa: B902 - any content at all: reported, never raised
        return f'calibration file {path} is corrupt ({exc}); using the configured values'
    est = estimator.estimate()
    return (f'loaded calibration {path}: μ {est.friction:.4g} ± {est.friction_sigma:.2g}, '
            f'e {est.restitution:.4g} ± {est.restitution_sigma:.2g}, '
            f'μ_s {est.striker_friction:.4g} ± {est.striker_friction_sigma:.2g} '
            f'({est.updates} strikes){note}')


def save_calibration(path, estimator, subject=None):
    """
    Write ``estimator`` (for ``subject``) to ``path`` atomically; OSError propagates.

    A ``path`` that is there and is not a regular file (a device, a pipe) is not replaced.
    """
    if os.path.lexists(path) and not stat.S_ISREG(os.stat(path).st_mode):
        raise OSError(errno.EEXIST, 'there and not a regular file: not replaced', path)
    data = {'values': estimator.estimate().as_values(), 'state': estimator.to_dict(),
            'calibrates': subject}
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix='.calibration-', suffix='.json', dir=folder)
    try:
        with os.fdopen(fd, 'w', encoding='utf-8') as fh:
            json.dump(data, fh, indent=2)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _no_constant(name):
    raise ValueError(f'{name} is not a number a calibration may hold')


def _difference(calibrates, subject):
    """Return the first parameter in which ``calibrates`` differs from ``subject``, or ''."""
    if not isinstance(calibrates, dict):
        return 'the file does not say what it calibrates'
    for name, want in subject.items():
        have = calibrates.get(name)
        if not _same(have, want):
            return f'{name} {have!r}, not {want!r}'
    return ''


def _same(a, b):
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, bool) or isinstance(b, bool):
        return a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(a, b, rel_tol=SAME_VALUE, abs_tol=0.0)
    return a == b
