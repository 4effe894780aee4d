# Copyright 2026 impulse_ros maintainers
# Licensed under the Apache License, Version 2.0 (see LICENSE).
"""ament_pep257 over the package, the tests and the benchmarks, in ament's configuration."""
import os

from ament_pep257.main import main
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PATHS = [os.path.join(ROOT, p) for p in ('impulse_ros', 'test', 'benchmarks', 'setup.py')]


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = main(argv=PATHS)
    assert rc == 0, 'Found code style errors / warnings'
