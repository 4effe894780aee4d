"""Both running nodes hold to msg_schemas/topics.yaml: their real publishers and subscriptions."""

import os

import pytest
import rclpy
from ros_harness import Loop
import yaml

SCHEMA = os.path.join(os.path.dirname(__file__), '..', '..', 'msg_schemas', 'topics.yaml')
INFRA = {'/rosout', '/parameter_events'}


@pytest.fixture(scope='module')
def contract():
    with open(SCHEMA) as fh:
        return yaml.safe_load(fh)


def test_schema_is_complete(contract):
    for name, t in contract['topics'].items():
        assert not name.startswith('/'), 'names are relative so namespaces apply'
        for key in ('type', 'publishers', 'subscribers', 'frame', 'units', 'semantics'):
            assert key in t, f'{name} lacks {key}'
    assert set(contract['qos_default']) == {'reliability', 'durability', 'history', 'depth'}


def _instantiate(contract, neighbours):
    """Return the contract's topics with ``<name>`` replaced by each neighbour's name."""
    out = {}
    for name, t in contract['topics'].items():
        if '<name>' in name:
            out.update({name.replace('<name>', n): t for n in neighbours})
        else:
            out[name] = t
    return {'topics': out}


@pytest.mark.parametrize('neighbours', [(), ('ring', 'post')], ids=['alone', 'neighbours'])
def test_nodes_match_contract(contract, neighbours):
    rclpy.init()
    params = {'neighbours.names': list(neighbours)} if neighbours else {}
    for k, n in enumerate(neighbours):
        params[f'neighbours.{n}.initial_x'] = 0.3 + 0.2 * k
    loop = Loop(**params)
    contract = dict(contract, **_instantiate(contract, neighbours))
    try:
        loop.wait_connected()
        probe = loop.client
        for node in ('sim_puck', 'impulse_planner'):
            want_pub = {
                ('/' + n, t['type'])
                for n, t in contract['topics'].items()
                if node in t['publishers']
            }
            want_sub = {
                ('/' + n, t['type'])
                for n, t in contract['topics'].items()
                if node in t['subscribers']
            }

            def graph():
                pubs = {
                    (n, ty)
                    for n, types in probe.get_publisher_names_and_types_by_node(node, '/')
                    for ty in types
                    if n not in INFRA
                }
                subs = {
                    (n, ty)
                    for n, types in probe.get_subscriber_names_and_types_by_node(node, '/')
                    for ty in types
                    if n not in INFRA
                }
                return pubs, subs

            assert loop.spin_until(lambda: graph() == (want_pub, want_sub), 5.0), (
                node,
                graph(),
                want_pub,
                want_sub,
            )
        # QoS of the data topics as declared.
        for info in probe.get_publishers_info_by_topic(
            '/puck/pose'
        ) + probe.get_subscriptions_info_by_topic('/goal_pose'):
            qos = info.qos_profile
            assert qos.reliability.name.lower() == contract['qos_default']['reliability']
            assert qos.durability.name.lower() == contract['qos_default']['durability']
    finally:
        loop.close()
        rclpy.shutdown()
