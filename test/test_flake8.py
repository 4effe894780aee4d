# Copyright 2026 impulse_ros maintainers
# Licensed under the Apache License, Version 2.0 (see LICENSE).
"""ament_flake8 over the package, the tests and the benchmarks, in ament's configuration."""
import os

from ament_flake8.main import main_with_errors
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: Checked in three parts (here and by test_pep257), so that parallel runs (-n 2) share the
#: work; the last takes the tests and whatever else the package holds.
SPLIT = ('mechanics', 'goal', 'sim', 'nodes')
PARTS = [['impulse_ros/mechanics'],
         ['impulse_ros/goal', 'impulse_ros/sim', 'impulse_ros/nodes', 'benchmarks', 'setup.py'],
         ['test', *(f'impulse_ros/{f}' for f in sorted(os.listdir(f'{ROOT}/impulse_ros'))
                    if f not in SPLIT + ('__pycache__',))]]
PART_IDS = ['mechanics', 'goal-sim-nodes-benchmarks', 'rest']


@pytest.mark.flake8
@pytest.mark.linter
@pytest.mark.parametrize('part', PARTS, ids=PART_IDS)
def test_flake8(part):
    rc, errors = main_with_errors(argv=[os.path.join(ROOT, p) for p in part])
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
