"""`play` and `record` take ROS remaps (issue 23): `--remap FROM:=TO` as `ros2 bag play` has,
and `--ros-args -r FROM:=TO`; so two monitors' inputs can be fed from two bags at once. Live:
`play` processes and `record` processes against nodes in this process.

Oracles: the bags' own serialized messages (`bag_joint_states`), compared byte for byte with
what a subscription here received on each remapped topic, and with what `record` wrote under
the bag's name.
"""
import signal
import subprocess
import sys
import threading
import time

import pytest
from bag_fixtures import PAPER_BAGS, ROOT, files_in

rclpy = pytest.importorskip('rclpy')

from sensor_msgs.msg import JointState  # noqa: E402

from uwarm_manip.apps.cli import main  # noqa: E402
from uwarm_manip.bag.play import BagPlayer, bag_joint_states  # noqa: E402

TOPICS = ('/joint_states', '/rov1/joint_states', '/rov2/joint_states')


def played(bag):
    return [bytes(data) for _, data in bag_joint_states(bag, '/joint_states')]


class Listener:
    """Raw subscriptions on TOPICS in a context of its own, spun in a thread."""

    def __enter__(self):
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('remap_listener', context=self.context)
        self.received = {topic: [] for topic in TOPICS}
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        for topic in TOPICS:
            self.node.create_subscription(JointState, topic, self.received[topic].append, qos,
                                          raw=True)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def play(bag, *remap):
    return subprocess.Popen([sys.executable, '-m', 'uwarm_manip.apps.cli', 'play', bag,
                             '--rate', '10', '--subscribers', '1', '--wait', '30', *remap],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_two_bags_played_onto_two_remapped_topics_at_once():
    with Listener() as listener:
        one = play(PAPER_BAGS[0], '--remap', '/joint_states:=/rov1/joint_states')
        two = play(PAPER_BAGS[1], '--ros-args', '-r', '/joint_states:=/rov2/joint_states')
        out_one, err_one = one.communicate(timeout=120)
        out_two, err_two = two.communicate(timeout=120)
        time.sleep(0.5)
    assert one.returncode == 0 and two.returncode == 0, err_one + err_two
    assert out_one == f'published {len(played(PAPER_BAGS[0]))} JointState messages on ' \
                      f'/rov1/joint_states\n'
    assert out_two.endswith(' on /rov2/joint_states\n'), out_two
    assert [bytes(m) for m in listener.received['/rov1/joint_states']] == played(PAPER_BAGS[0])
    assert [bytes(m) for m in listener.received['/rov2/joint_states']] == played(PAPER_BAGS[1])
    assert listener.received['/joint_states'] == []


class Publishers:
    """Two bags played in loops here: one on /rov2/joint_states (rcl remap of this context),
    one on /joint_states."""

    def __enter__(self):
        self.contexts, self.players, self.threads = [], [], []
        self.stop = threading.Event()
        for k, (bag, args) in enumerate(((PAPER_BAGS[1], ['--ros-args', '-r',
                                           '/joint_states:=/rov2/joint_states']),
                                          (PAPER_BAGS[0], []))):
            context = rclpy.Context()
            rclpy.init(args=['test', *args], context=context)
            node = rclpy.create_node(f'remap_publisher_{k}', context=context)
            self.contexts.append((context, node))
            self.players.append(BagPlayer(node, bag, rate=10.0, loop=True))
        return self

    def start(self, process):
        """Once the recorder subscribed to /rov2/joint_states (it never subscribes to the
        other), both play."""
        assert self.players[0].wait_for_subscribers(30), \
            process.communicate()[1] if process.poll() is not None else 'no subscriber'
        for player in self.players:
            thread = threading.Thread(target=player.run, args=(self.stop,), daemon=True)
            thread.start()
            self.threads.append(thread)

    def __exit__(self, *exc):
        self.stop.set()
        for thread in self.threads:
            thread.join(timeout=10)
        for context, node in self.contexts:
            node.destroy_node()
            rclpy.shutdown(context=context)


@pytest.mark.parametrize('remap', [['--remap', '/joint_states:=/rov2/joint_states'],
                                   ['--ros-args', '-r', '/joint_states:=/rov2/joint_states']])
def test_record_takes_a_remapped_topic_under_the_bag_name(tmp_path, remap):
    """/rov2/joint_states of the graph recorded as /joint_states; the graph's own
    /joint_states (another bag) is not recorded. Stopped with Ctrl-C once both have played
    for 3 s: the time discovery takes on a loaded machine is not part of the window (a
    `--duration 4` window, which starts before discovery, once ended before the recorder
    and the player here had found each other)."""
    from rosbags.highlevel import AnyReader
    with Publishers() as publishers:
        process = subprocess.Popen([sys.executable, '-m', 'uwarm_manip.apps.cli', 'record',
                                    '-o', 'rec.mcap', '/joint_states', *remap], cwd=tmp_path,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            publishers.start(process)
            time.sleep(3.0)
            process.send_signal(signal.SIGINT)
            out, err = process.communicate(timeout=60)
        finally:
            if process.poll() is None:
                process.kill()
    assert process.returncode == 0, err
    assert files_in(tmp_path) == {'rec.mcap'}
    assert '/joint_states: ' in out and '(from /rov2/joint_states)' in out, out
    with AnyReader([tmp_path / 'rec.mcap']) as reader:
        assert [c.topic for c in reader.connections] == ['/joint_states']
        recorded = [bytes(raw) for _, _, raw in reader.messages()]
    source = played(PAPER_BAGS[1])
    assert len(recorded) > 10
    first = source.index(recorded[0])
    assert recorded == [source[(first + k) % len(source)] for k in range(len(recorded))]


@pytest.mark.parametrize('arguments, message', [
    (['play', PAPER_BAGS[0], '--remap', 'joint_states'],
     '--remap joint_states: expected FROM:=TO, e.g. /joint_states:=/rov2/joint_states'),
    (['play', PAPER_BAGS[0], '--ros-args', '-r', 'joint_states'],
     "Couldn't parse remap rule: '-r joint_states'"),
    (['record', '-o', 'x.mcap', '--remap', '/a:=//b'],
     "--remap /a:=//b: '//b' is not a valid ROS topic name"),
    (['record', '-o', 'x.mcap', '--ros-args', '--nonsense'],
     'unknown ROS argument(s) --nonsense after --ros-args'),
])
def test_bad_remaps_are_one_line(arguments, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(arguments) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and message in err, err
    assert files_in(tmp_path) == set()
