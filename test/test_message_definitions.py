"""`ros.message_definitions` (the installed packages' .msg files through rosbags' parser)
against rosbags' own ROS 2 Jazzy type store, the oracle (this environment's packages are
Jazzy's): the same definition text and RIHS01 hash for every type the node publishes and the
types the bags hold; and a clear refusal of a type no prefix has."""
import pytest

from uwarm_manip.bag.source import typestore
from uwarm_manip.ros.message_definitions import message_definitions
from uwarm_manip.ros.topics import OutputConfig, output_topics

TYPES = sorted({*output_topics(OutputConfig()).values(), 'sensor_msgs/msg/JointState',
                'sensor_msgs/msg/Imu', 'nav_msgs/msg/Odometry',
                'geometry_msgs/msg/Vector3Stamped', 'builtin_interfaces/msg/Time'})


def test_the_definitions_and_hashes_are_rosbags_jazzy_stores():
    jazzy = typestore()
    found = message_definitions(TYPES)
    assert sorted(found) == TYPES and len(TYPES) >= 7
    for msgtype in TYPES:
        assert found[msgtype] == (jazzy.generate_msgdef(msgtype, ros_version=2)[0],
                                  jazzy.hash_rihs01(msgtype)), msgtype
    assert 'MSG: geometry_msgs/Point' in found['visualization_msgs/msg/MarkerArray'][0]


def test_a_type_no_package_has_is_refused_by_name():
    with pytest.raises(LookupError, match=r'no_such_msgs/msg/Thing: no no_such_msgs/msg/'
                                          r'Thing\.msg under share/ of'):
        message_definitions(['no_such_msgs/msg/Thing'])
