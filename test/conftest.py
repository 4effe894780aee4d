"""Shared fixtures.  DDS isolation: every test process gets its own ROS domain."""
import os

# Set before rclpy is imported anywhere: no discovery beyond this host, and a
# domain of our own so parallel test runs on one machine cannot cross-talk.
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ['ROS_DOMAIN_ID'] = str(1 + os.getpid() % 100)

import pytest  # noqa: E402

from impulse_ros.mechanics import SlidingObject, Striker  # noqa: E402

SHAPES = {
    'disc': dict(mass=0.1, radius=0.05, support='disc'),
    'ring': dict(mass=0.1, radius=0.05, support='ring', inertia=0.1 * 0.05 ** 2),
    'puck': dict(mass=0.17, radius=0.038, support='ring'),
    'annulus': dict(mass=0.2, radius=0.04, support='annulus', support_inner_radius=0.025),
}


@pytest.fixture(scope='session', params=sorted(SHAPES))
def obj(request):
    return SlidingObject(friction=0.25, **SHAPES[request.param])


@pytest.fixture(scope='session')
def puck():
    return SlidingObject(friction=0.25, **SHAPES['puck'])


@pytest.fixture(scope='session')
def striker():
    return Striker(friction=0.3, restitution=0.5, max_speed=3.0)
