"""Live round trip: play a bundled bag into the monitor node, record its input and output,
`check` the recording (passes), then tampered copies (fail). Plus `record` as a command,
stopped with Ctrl-C (SIGINT), leaves a valid MCAP file."""
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from bag_fixtures import PAPER_ARM, PAPER_BAGS, ROOT, files_in

rclpy = pytest.importorskip('rclpy')

from uwarm_manip.apps.cli import main  # noqa: E402
from uwarm_manip.apps.live import record_live_run  # noqa: E402
from uwarm_manip.bag.check import check  # noqa: E402
from uwarm_manip.bag.output import McapBagWriter  # noqa: E402
from uwarm_manip.bag.play import BagPlayer  # noqa: E402
from uwarm_manip.description.arm_file import load_arm  # noqa: E402
from uwarm_manip.files.atomic import AtomicOutputs  # noqa: E402

TOL = 1e-9
SCALED_WATER = '/manipulability_monitor/water/scaled/measure'


@pytest.fixture(scope='module')
def live_recording(tmp_path_factory):
    """A recording (MCAP path) of the monitor fed with the [0.7, 0.7] paper sweep at 5x
    (50 Hz input, 200 Hz ticks, diagnostics at their default rate, 10 Hz)."""
    target = tmp_path_factory.mktemp('live') / 'live.mcap'
    counts, _ = record_live_run(PAPER_BAGS[1], target, PAPER_ARM, rate=5.0, parameters=[
        ('rate_hz', 200.0), ('stale_timeout_s', 30.0), ('marker_rate_hz', 0.0)])
    return target, counts


def test_recording_has_input_and_output_with_types_and_qos(live_recording):
    from rosbags.highlevel import AnyReader
    path, counts = live_recording
    assert counts['/joint_states'] == 101
    with AnyReader([Path(path)]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types['/joint_states'] == 'sensor_msgs/msg/JointState'
        assert types['/diagnostics'] == 'diagnostic_msgs/msg/DiagnosticArray'
        assert types[SCALED_WATER] == 'std_msgs/msg/Float64'
        for con in reader.connections:
            qos = con.ext.offered_qos_profiles
            assert qos and qos[0].reliability.name == 'RELIABLE', con.topic


def test_check_of_a_live_run_passes(live_recording, capsys):
    path, _ = live_recording
    arm = load_arm(PAPER_ARM)
    report = check(str(path), arm)
    assert report.ticks >= 10, report.lines(TOL)      # diagnostics at 10 Hz for ~2 s
    assert report.unmatched_ticks == 0 and report.unassigned_floats == 0
    assert not report.failed(TOL), '\n'.join(report.lines(TOL))
    sources = {d.source for d in report.deviations}
    assert SCALED_WATER in sources and 'diagnostics' in sources
    float_counts = [d.count for d in report.deviations if d.source == SCALED_WATER]
    assert float_counts[0] >= 50                        # every input evaluated once or so
    assert main(['check', str(path), '--arm', PAPER_ARM]) == 0
    assert 'PASS' in capsys.readouterr().out


def test_check_of_a_run_with_joints_that_do_not_match_the_arm_is_an_input_error(
        live_recording, capsys):
    path, _ = live_recording
    assert main(['check', str(path), '--arm', 'config/arms/rov_arm_6dof.yaml']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert 'no JointState the node would accept for arm rov_arm_6dof' in err[0]
    assert 'missing_joint' in err[0]


def test_check_of_a_namespaced_run_finds_the_node_by_its_recorded_name(tmp_path, capsys):
    """A monitor in /rov: its outputs, input and status name are /rov/...; check passes with
    --namespace /rov and, without it, says which node the bag has (exit 2)."""
    target = tmp_path / 'rov.mcap'
    counts, _ = record_live_run(PAPER_BAGS[1], target, PAPER_ARM, rate=5.0, namespace='/rov',
                                parameters=[('rate_hz', 200.0), ('stale_timeout_s', 30.0),
                                            ('marker_rate_hz', 0.0)])
    assert counts['/rov/joint_states'] == 101
    assert counts['/rov/manipulability_monitor/water/scaled/measure'] > 0
    assert not any(t.startswith('/manipulability_monitor') for t in counts)
    assert main(['check', str(target), '--arm', PAPER_ARM, '--topic', '/rov/joint_states',
                 '--namespace', '/rov']) == 0
    assert 'PASS' in capsys.readouterr().out
    assert main(['check', str(target), '--arm', PAPER_ARM, '--topic', '/rov/joint_states']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'no diagnostics of node /manipulability_monitor' in err[0], err
    assert 'the bag has those of /rov/manipulability_monitor' in err[0]


def rewrite(source, target, change):
    """Copy a bag message by message; change(topic, index, msg) may modify deserialized
    rclpy messages in place (index counts per topic)."""
    from rclpy.serialization import deserialize_message, serialize_message
    from rosbags.highlevel import AnyReader

    from uwarm_manip.ros.topics import message_class
    with AtomicOutputs() as outputs:
        writer = McapBagWriter(outputs.scratch(target))
        seen = {}
        with AnyReader([Path(source)]) as reader:
            for con in reader.connections:
                writer.add_topic(con.topic, con.msgtype, con.ext.offered_qos_profiles)
            for con, log_ns, raw in reader.messages():
                index = seen.get(con.topic, 0)
                seen[con.topic] = index + 1
                msg = deserialize_message(bytes(raw), message_class(con.msgtype))
                if change(con.topic, index, msg):
                    raw = serialize_message(msg)
                writer.write(con.topic, log_ns, bytes(raw))
        writer.close(outputs.add(target))


def test_tampered_recordings_fail_check(live_recording, tmp_path, capsys):
    path, _ = live_recording

    def scale_float(topic, index, msg):
        if topic == SCALED_WATER and index == 7:
            msg.data *= 1.001
            return True
        return False

    def move_input(topic, index, msg):
        if topic == '/joint_states' and index == 40:
            msg.position[0] += 1e-3
            return True
        return False

    def edit_diagnostics(topic, index, msg):
        if topic == '/diagnostics' and index == 12:
            for kv in msg.status[0].values:
                if kv.key == 'air/shifted/measure':
                    kv.value = repr(float(kv.value) * 0.99)
            return True
        return False

    for name, change, expected in (('float', scale_float, SCALED_WATER),
                                   ('input', move_input, ''),
                                   ('diagnostics', edit_diagnostics, 'air/shifted/measure')):
        target = tmp_path / f'{name}.mcap'
        rewrite(path, target, change)
        assert main(['check', str(target), '--arm', PAPER_ARM]) == 1, name
        out = capsys.readouterr().out
        failing = [line for line in out.splitlines() if line.endswith('FAIL')]
        assert any(line.startswith(expected) or expected in line for line in failing), out
        assert out.strip().splitlines()[-1].startswith('FAIL')


def test_float_topics_missing_their_first_messages_still_pass(live_recording, tmp_path):
    """A recorder that subscribed late to one topic: its messages shift against the ticks."""
    from rosbags.highlevel import AnyReader
    path, _ = live_recording
    target = tmp_path / 'late.mcap'
    with AtomicOutputs() as outputs:
        writer = McapBagWriter(outputs.scratch(target))
        seen = 0
        with AnyReader([Path(path)]) as reader:
            for con in reader.connections:
                writer.add_topic(con.topic, con.msgtype, con.ext.offered_qos_profiles)
            for con, log_ns, raw in reader.messages():
                if con.topic == SCALED_WATER:
                    seen += 1
                    if seen <= 5:
                        continue
                writer.write(con.topic, log_ns, bytes(raw))
        writer.close(outputs.add(target))
    arm = load_arm(PAPER_ARM)
    report = check(str(target), arm)
    assert not report.failed(TOL), '\n'.join(report.lines(TOL))
    full = check(str(path), arm)
    count = [d.count for d in report.deviations if d.source == SCALED_WATER]
    assert count == [d.count - 5 for d in full.deviations if d.source == SCALED_WATER]


def test_record_command_stops_cleanly_on_sigint(tmp_path):
    """`uwarm-manip record` in a subprocess, a player here, SIGINT: a complete MCAP file, and
    nothing else left."""
    from rosbags.highlevel import AnyReader
    target = tmp_path / 'rec.mcap'
    env = dict(os.environ)     # PYTHONPATH: the package under test (test/conftest.py)
    process = subprocess.Popen([sys.executable, '-m', 'uwarm_manip.apps.cli', 'record', '-o',
                                str(target), '/joint_states'], env=env, cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bag_test_sigint_player', context=context)
    stop = threading.Event()
    try:
        player = BagPlayer(node, PAPER_BAGS[0], rate=10.0, loop=True)
        assert player.wait_for_subscribers(20), process.stderr.read() if process.poll() else ''
        worker = threading.Thread(target=player.run, args=(stop,), daemon=True)
        worker.start()
        time.sleep(1.5)
        assert 'rec.mcap' in files_in(tmp_path)      # written where asked, as it comes
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=20)
    finally:
        stop.set()
        node.destroy_node()
        rclpy.shutdown(context=context)
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0, err
    assert files_in(tmp_path) == {'rec.mcap'}
    with AnyReader([target]) as reader:
        assert [c.topic for c in reader.connections] == ['/joint_states']
        assert reader.message_count > 10
        assert sum(1 for _ in reader.messages()) == reader.message_count
    assert 'wrote' in out


def test_record_duration_ends_the_recording_by_itself(tmp_path):
    """`record --duration 1` of a topic nobody publishes: the recorder stops on its own after
    1 s (no signal), writes a valid, empty MCAP file, warns of the topic and exits 1."""
    from rosbags.highlevel import AnyReader
    started = time.monotonic()
    process = subprocess.run([sys.executable, '-m', 'uwarm_manip.apps.cli', 'record', '-o',
                              'rec.mcap', '/uwarm_test/never', '--duration', '1'],
                             cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert time.monotonic() - started >= 1.0
    assert process.returncode == 1, process.stderr
    assert process.stderr.strip().splitlines()[-1] == \
        'uwarm-manip record: warning: never published: /uwarm_test/never'
    assert process.stdout.startswith('wrote rec.mcap: 0 messages on 0 topics'), process.stdout
    assert files_in(tmp_path) == {'rec.mcap'}
    with AnyReader([tmp_path / 'rec.mcap']) as reader:
        assert reader.connections == [] and reader.message_count == 0


@pytest.mark.parametrize('listener', [True, False], ids=['topic-known-before-play',
                                                         'topic-appears-with-play'])
def test_record_started_before_play_misses_no_message(tmp_path, listener):
    """`uwarm-manip record /joint_states /never/published`, then `play` of a sweep bag (101
    messages, at 100 Hz: slow enough for a loaded machine to take all): every message recorded,
    whether the topic was known before play (another node
    subscribes: the monitor, and the recorder subscribes before the publisher exists) or
    appears with the player's publisher. Three processes, as a user runs them: a player just
    started must first discover the recorder, which can take seconds (`--subscribers N`).
    The topic that never appears: a one-line warning and exit 1."""
    from rosbags.highlevel import AnyReader
    target = tmp_path / 'rec.mcap'
    env = dict(os.environ)     # PYTHONPATH: the package under test (test/conftest.py)
    process = subprocess.Popen([sys.executable, '-m', 'uwarm_manip.apps.cli', 'record', '-o',
                                str(target), '/joint_states', '/never/published'], env=env,
                               cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bag_test_graph', context=context)
    monitor = None
    try:
        if listener:                 # the monitor, in a process of its own
            monitor = subprocess.Popen([sys.executable, '-m', 'uwarm_manip.apps.cli', 'monitor'],
                                       env=env, cwd=ROOT, stdout=subprocess.DEVNULL,
                                       stderr=subprocess.DEVNULL)
            deadline = time.monotonic() + 20.0
            while node.count_subscribers('/joint_states') < 2:     # the monitor's, the recorder's
                assert time.monotonic() < deadline and process.poll() is None, 'no recorder'
                time.sleep(0.02)
        else:
            time.sleep(1.0)          # the recorder started (no graph sign of it yet)
        play = subprocess.run([sys.executable, '-m', 'uwarm_manip.apps.cli', 'play',
                               PAPER_BAGS[1], '--rate', '2', '--wait', '20',
                               '--subscribers', '2' if listener else '1'], env=env, cwd=ROOT,
                              capture_output=True, text=True, timeout=60)
        assert play.returncode == 0, play.stderr
        time.sleep(0.5)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=20)
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)
        for child in (process, monitor):
            if child is not None and child.poll() is None:
                child.kill()
                child.wait()
    assert 'published 101 JointState messages' in play.stdout
    assert process.returncode == 1, err
    assert err.strip().splitlines()[-1] == \
        'uwarm-manip record: warning: never published: /never/published'
    assert 'Traceback' not in err
    with AnyReader([target]) as reader:
        assert [c.topic for c in reader.connections] == ['/joint_states']
        assert reader.message_count == 101
    assert '/joint_states: 101 messages, first seen ' in out, out
