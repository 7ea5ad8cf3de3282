"""`ros.message_definitions` (the installed packages' .msg files through rosbags' parser)
against rosbags' own ROS 2 Jazzy type store, the oracle (this environment's packages are
Jazzy's): the same definition text and RIHS01 hash for every type the node publishes and the
types the bags hold; and a clear refusal of a type no prefix has (`replay --out` then
refuses in one line and leaves nothing)."""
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


def test_replay_out_without_the_packages_definitions_is_refused_in_one_line(tmp_path,
                                                                            monkeypatch):
    from bag_fixtures import PAPER_ARM, PAPER_BAGS

    from uwarm_manip.bag.errors import BagOutputError
    from uwarm_manip.bag.replay import replay
    from uwarm_manip.description.arm_file import load_arm
    from uwarm_manip.ros import message_definitions as definitions
    monkeypatch.setattr(definitions, 'prefixes', lambda: [str(tmp_path)])
    out = tmp_path / 'o.mcap'
    with pytest.raises(BagOutputError, match=r'--out: message type .*: no .*\.msg under share/'):
        replay(PAPER_BAGS[0], load_arm(PAPER_ARM), out=str(out), jobs=1, quiet=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == []       # nothing left behind
