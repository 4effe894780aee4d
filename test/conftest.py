"""Shared fixtures.  DDS isolation: every test process gets a ROS domain of its own."""

import fcntl
import os


def _claim_domain():
    """Lock a free domain id (1–101) for this process, so parallel runs cannot cross-talk."""
    for i in range(101):
        dom = 1 + (os.getpid() + i) % 101
        fh = open(f'/tmp/impulse_ros_test_domain_{dom}.lock', 'w')
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        return dom, fh
    raise RuntimeError('no free ROS domain id for the tests')


# Before rclpy is imported anywhere: discovery stays on this host, in our own domain
# (subprocesses of the cross-process tests inherit both).
_DOMAIN, _DOMAIN_LOCK = _claim_domain()
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(_DOMAIN)

from impulse_ros.mechanics import SlidingObject, Striker  # noqa: E402
import pytest  # noqa: E402

NODES = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'nodes')


def pytest_addoption(parser):
    parser.addoption(
        '--slow', action='store_true',
        help='also run the long reference checks marked slow (scripts/test and CI do)')


def pytest_collection_modifyitems(config, items):
    """
    Mark every test of the nodes' folder ``ros``; skip the ``slow`` ones unless asked for.

    Node tests run real nodes on real DDS.  The long reference checks run with ``--slow``
    (``scripts/test``, hence CI, passes it), when ``-m`` names ``slow`` itself or when a test
    is asked for by its node id, as numpy and scipy leave theirs to a full mode, so that
    ``pytest -m 'not ros'`` stays quick.
    """
    run_slow = config.getoption('--slow') or 'slow' in (config.getoption('-m') or '')
    named = tuple(_node_id(config, a) for a in config.args if '::' in a)   # asked for by name
    skip = pytest.mark.skip(reason='a long reference check: run with --slow')
    for item in items:
        if str(item.path).startswith(NODES + os.sep):
            item.add_marker(pytest.mark.ros)
        if (not run_slow and item.get_closest_marker('slow') is not None
                and not item.nodeid.startswith(named)):
            item.add_marker(skip)


def _node_id(config, arg):
    """Return the node id of a ``path::name`` argument, relative to the rootdir."""
    path, _, rest = arg.partition('::')
    return os.path.relpath(os.path.abspath(path), str(config.rootpath)) + '::' + rest


SHAPES = {
    'disc': {'mass': 0.1, 'radius': 0.05, 'support': 'disc'},
    'ring': {'mass': 0.1, 'radius': 0.05, 'support': 'ring', 'inertia': 0.1 * 0.05**2},
    'puck': {'mass': 0.17, 'radius': 0.038, 'support': 'ring'},
    'annulus': {'mass': 0.2, 'radius': 0.04, 'support': 'annulus', 'support_inner_radius': 0.025},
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


@pytest.fixture(scope='module')
def ros():
    """One rclpy context for a module of node tests (``pytestmark = usefixtures('ros')``)."""
    import rclpy
    rclpy.init()
    yield
    rclpy.shutdown()
