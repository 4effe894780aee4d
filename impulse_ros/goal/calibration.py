"""
The calibration file: what was learnt about the table, kept across runs.

JSON with the estimator's state (:meth:`TableEstimator.to_dict`) plus the
values and sigmas for people.  Written atomically (a temporary file in the
same directory, then ``os.replace``), so a crash mid-write leaves the old file.
"""
from __future__ import annotations

import json
import os
import tempfile

__all__ = ['load_calibration', 'save_calibration']


def load_calibration(path, estimator):
    """
    Load ``path`` into ``estimator``; return one line saying what happened.

    A missing, unreadable or corrupt file leaves the estimator as it was (the
    configured values) and says why; it never raises.
    """
    try:
        with open(path, encoding='utf-8') as fh:
            data = json.load(fh)
        estimator.load_dict(data['state'])
    except FileNotFoundError:
        return f'no calibration file {path} yet; starting from the configured values'
    except OSError as exc:
        return f'cannot read calibration file {path} ({exc.strerror}); using the configured values'
    except (ValueError, KeyError, TypeError) as exc:
        return f'calibration file {path} is corrupt ({exc}); using the configured values'
    est = estimator.estimate()
    return (f'loaded calibration {path}: μ {est.friction:.4g} ± {est.friction_sigma:.2g}, '
            f'e {est.restitution:.4g} ± {est.restitution_sigma:.2g}, '
            f'μ_s {est.striker_friction:.4g} ± {est.striker_friction_sigma:.2g} '
            f'({est.updates} strikes)')


def save_calibration(path, estimator):
    """Write ``estimator`` to ``path`` atomically; OSError propagates to the caller."""
    data = {'values': estimator.estimate().as_values(), 'state': estimator.to_dict()}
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
