# Copyright 2026 impulse_ros maintainers
# Licensed under the Apache License, Version 2.0 (see LICENSE).
"""ament_flake8 over the package, the tests and the benchmarks, in ament's configuration."""
import os

from ament_flake8.main import main_with_errors
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PATHS = [os.path.join(ROOT, p) for p in ('impulse_ros', 'test', 'benchmarks', 'setup.py')]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    rc, errors = main_with_errors(argv=PATHS)
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
