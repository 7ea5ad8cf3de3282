"""The executor's hand-over to the tick thread (issue 24): one frozen Configuration swapped
whole, and publishers destroyed only once the tick thread adopted the change that retired them.

Oracles: the dataclass contract (a snapshot cannot be edited, each change is a new one with
the generation one more, the old one unchanged), rclpy's own serializer for the water-current
messages, and a recording fake node for the publishers' lifetimes.
"""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest
from geometry_msgs.msg import Vector3Stamped
from rclpy.serialization import serialize_message

from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.files.paths import package_file
from uwarm_manip.ros.configuration import (
    Configuration,
    with_current,
    with_incompatible_qos,
    with_refused_description,
)
from uwarm_manip.ros.parameter_table import BY_NAME
from uwarm_manip.ros.parameters import SETTINGS_PARAMETERS, settings_from
from uwarm_manip.ros.publishing import Publishers
from uwarm_manip.ros.topics import OutputConfig, output_topics


@pytest.fixture(scope='module')
def config():
    arm = load_arm(package_file('config/arms/paper_2link.yaml'))
    values = {name: BY_NAME[name].default_value() for name in SETTINGS_PARAMETERS}
    return Configuration(settings_from(values, arm), arm, {})


def _current(x, y, z, frame=''):
    msg = Vector3Stamped()
    msg.header.frame_id = frame
    msg.vector.x, msg.vector.y, msg.vector.z = x, y, z
    return serialize_message(msg)


def test_a_snapshot_cannot_be_edited_and_a_change_is_a_new_one(config):
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.rejected_current = 3
    after, problem = with_current(config, _current(0.1, -0.2, 0.3))
    assert problem is None and after is not config
    assert after.generation == config.generation + 1
    assert after.water_current.tolist() == [0.1, -0.2, 0.3]
    assert config.current is None                       # the old snapshot is as it was
    assert np.array_equal(config.water_current, config.settings.water_current)
    with pytest.raises(ValueError):                     # the vector in force is read-only
        after.current[0] = 5.0
    assert after.status_fields()['current_source'] == 'topic'
    assert config.status_fields()['current_source'] == 'parameter'


def test_a_refused_current_is_counted_and_the_old_one_stays(config):
    good, _ = with_current(config, _current(0.1, 0.0, 0.0))
    limit = config.settings.limits.water_current
    worse, problem = with_current(good, _current(2 * limit, 0.0, 0.0))
    assert problem and worse.rejected_current == 1 and worse.current is good.current
    framed, problem = with_current(good, _current(0.0, 0.0, 0.0, frame='world'))
    assert "is not the arm base frame" in problem and framed.current is good.current
    broken, problem = with_current(good, b'\x00\x01\x00\x00\x01')
    assert problem and broken.rejected_current == 1


def test_the_executors_counts_are_snapshots_too(config):
    one, first = with_incompatible_qos(config, '/joint_states', 'RELIABILITY', 2)
    two, again = with_incompatible_qos(one, '/joint_states', 'DURABILITY', 1)
    assert first and not again
    assert dict(two.incompatible_qos) == {'/joint_states': 3} and dict(one.incompatible_qos) == {
        '/joint_states': 2} and dict(config.incompatible_qos) == {}
    with pytest.raises(TypeError):
        two.incompatible_qos['/x'] = 1                  # a read-only mapping
    assert two.status_fields()['last_incompatible_qos'] == '/joint_states: DURABILITY'
    waiting = dataclasses.replace(config, arm=None)
    refused = with_refused_description(waiting, 'not  a\nURDF', '/robot_description')
    assert refused.descriptions_refused == 1 and 'not  a\nURDF' in refused.last_description_error
    assert refused.waiting_for.startswith('a usable robot_description on topic '
                                          '/robot_description')


class _Node:
    def __init__(self):
        self.created, self.destroyed = [], []

    def create_publisher(self, _type, topic, _depth):
        publisher = SimpleNamespace(topic=topic)
        self.created.append(publisher)
        return publisher

    def destroy_publisher(self, publisher):
        self.destroyed.append(publisher.topic)


def test_a_retired_publisher_lives_until_the_tick_thread_adopted_the_change():
    node = _Node()
    publishers = Publishers(node)
    both = OutputConfig()
    water = OutputConfig(media=('water',))
    first = publishers.update(both, 0)
    assert set(first) == set(output_topics(both))
    second = publishers.update(water, 1)
    gone = set(first) - set(second)
    assert gone and set(second) == set(output_topics(water))
    assert all(first[t] is second[t] for t in second)          # kept ones are not remade
    publishers.retire(0)                   # the tick thread still publishes with generation 0
    assert node.destroyed == []
    publishers.retire(1)
    assert set(node.destroyed) == gone
    publishers.retire(5)
    assert len(node.destroyed) == len(gone)                    # each destroyed once
    with pytest.raises(TypeError):
        second['/x'] = None                                    # the tick thread's mapping
