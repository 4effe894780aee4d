# Copyright 2026 impulse_ros maintainers
# Licensed under the Apache License, Version 2.0 (see LICENSE).
"""ament_pep257 over the package, the tests and the benchmarks, in ament's configuration."""
import os

from ament_pep257.main import main
import pytest
from test_flake8 import PART_IDS, PARTS, ROOT


@pytest.mark.linter
@pytest.mark.pep257
@pytest.mark.parametrize('part', PARTS, ids=PART_IDS)
def test_pep257(part):
    rc = main(argv=[os.path.join(ROOT, p) for p in part])
    assert rc == 0, 'Found code style errors / warnings'
