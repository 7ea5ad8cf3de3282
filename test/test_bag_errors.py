"""Every bad input of the bag commands: one-line error, exit 2, and no file left behind."""
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from bag_fixtures import FETCH_BAG, PAPER_ARM, PAPER_BAGS, ROV_ARM, ROV_BAGS, files_in

from uwarm_manip.apps.cli import main
from uwarm_manip.bag.output import write_joint_state_bag


def run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.err.strip()


@pytest.fixture
def outdir(tmp_path):
    folder = tmp_path / 'out'
    folder.mkdir()
    return folder


def replay_args(bag, outdir, arm=ROV_ARM, *extra):
    return ['replay', str(bag), '--arm', arm, '--out', str(outdir / 'o.mcap'),
            '--csv', str(outdir / 'o.csv'), '--plot', str(outdir / 'o.png'), *extra]


def assert_bad_input(capsys, outdir, argv, *words):
    code, err = run(capsys, *argv)
    assert code == 2, err
    assert len(err.splitlines()) == 1, err
    assert err.startswith(f'uwarm-manip {argv[0]}: error: ')
    for word in words:
        assert word in err, (word, err)
    assert files_in(outdir) == set(), files_in(outdir)
    return err


def damaged_copies(tmp_path):
    """A truncated and a corrupted copy of the 6-joint MCAP bag, a truncated SQLite3 bag."""
    data = Path(ROV_BAGS[0]).read_bytes()
    (tmp_path / 'truncated.mcap').write_bytes(data[:len(data) // 2])
    corrupt = bytearray(data)
    corrupt[len(data) // 3:len(data) // 3 + 4000] = os.urandom(4000)
    (tmp_path / 'corrupt.mcap').write_bytes(bytes(corrupt))
    shutil.copytree(ROV_BAGS[1], tmp_path / 'sqlite_truncated')
    db = tmp_path / 'sqlite_truncated' / 'rov_arm_6dof_task.db3'
    db.write_bytes(db.read_bytes()[:db.stat().st_size // 2])
    return ['truncated.mcap', 'corrupt.mcap', 'sqlite_truncated']


def test_missing_file(capsys, outdir, tmp_path):
    assert_bad_input(capsys, outdir, replay_args(tmp_path / 'nothere.mcap', outdir),
                     'nothere.mcap', 'no such file')


def test_not_a_bag(capsys, outdir, tmp_path):
    for name in ('text.mcap', 'text.bag', 'text.db3', 'text.txt'):
        (tmp_path / name).write_text('hello, not a bag\n')
        assert_bad_input(capsys, outdir, replay_args(tmp_path / name, outdir), name,
                         'not a readable bag')


def test_truncated_or_corrupted_bag(capsys, outdir, tmp_path):
    for name in damaged_copies(tmp_path):
        err = assert_bad_input(capsys, outdir, replay_args(tmp_path / name, outdir), name)
        assert 'damaged' in err or 'truncated' in err or 'not a readable bag' in err


@pytest.mark.parametrize('jobs', ['1', '2'])
def test_zeroed_bytes_inside_a_chunk_are_not_lost_silently(capsys, outdir, tmp_path, jobs):
    """rosbags skips the records of an MCAP chunk zeroed in the middle without a word: the bag
    reads as 785 of its 1500 messages; replay compares with the index's count and refuses."""
    data = bytearray(Path(ROV_BAGS[0]).read_bytes())
    data[len(data) // 2:len(data) // 2 + 4096] = bytes(4096)
    bag = tmp_path / 'zeroed.mcap'
    bag.write_bytes(bytes(data))
    assert_bad_input(capsys, outdir, replay_args(bag, outdir, ROV_ARM, '--jobs', jobs),
                     'zeroed.mcap: damaged or truncated bag (its index counts 1500 messages '
                     'on /joint_states, 785 could be read)')


def test_topic_not_present_lists_the_topics(capsys, outdir):
    err = assert_bad_input(capsys, outdir, replay_args(FETCH_BAG, outdir),
                           'no topic /joint_states',
                           'calibration_joint_states (sensor_msgs/msg/JointState, 61 msgs)')
    assert 'topics in the bag' in err


def test_wrong_message_type(capsys, outdir, tmp_path):
    from uwarm_manip.bag.replay import replay
    from uwarm_manip.description.arm_file import load_arm
    arm = load_arm(PAPER_ARM)
    replay(PAPER_BAGS[0], arm, out=str(tmp_path / 'node.mcap'), jobs=1)
    assert_bad_input(capsys, outdir, replay_args(tmp_path / 'node.mcap', outdir, PAPER_ARM,
                                                 '--topic', '/diagnostics'),
                     'topic /diagnostics has type diagnostic_msgs/msg/DiagnosticArray',
                     'expected sensor_msgs/msg/JointState')


def test_empty_bag(capsys, outdir, tmp_path):
    write_joint_state_bag(str(tmp_path / 'empty.mcap'), [])
    assert_bad_input(capsys, outdir, replay_args(tmp_path / 'empty.mcap', outdir),
                     'holds no messages')


def test_joints_do_not_match_the_arm(capsys, outdir):
    assert_bad_input(capsys, outdir, replay_args(PAPER_BAGS[0], outdir, ROV_ARM),
                     'joints do not match the arm', 'missing joint(s) shoulder_yaw_joint',
                     'the message has joint1, joint2')
    assert_bad_input(capsys, outdir, replay_args(FETCH_BAG, outdir, ROV_ARM, '--topic',
                                                 'calibration_joint_states'),
                     'joints do not match the arm', 'wrist_flex_joint')


def test_no_usable_message(capsys, outdir, tmp_path):
    """First message fine, all others bad: what is usable is kept... here nothing is."""
    messages = [(10**9 + k, ('joint1', 'joint2'), [np.nan, 0.0], []) for k in range(5)]
    write_joint_state_bag(str(tmp_path / 'nan.mcap'), messages)
    assert_bad_input(capsys, outdir, replay_args(tmp_path / 'nan.mcap', outdir, PAPER_ARM),
                     'no usable JointState message', '5 non_finite')


def test_bad_options(capsys, outdir):
    for extra, words in ((['--every', '0'], '--every'), (['--jobs', '0'], '--jobs'),
                         (['--current', '1,2'], '--current')):
        assert_bad_input(capsys, outdir, replay_args(PAPER_BAGS[0], outdir, PAPER_ARM, *extra),
                         words)
    code, err = run(capsys, 'replay', PAPER_BAGS[0], '--arm', PAPER_ARM, '--out',
                    str(outdir / 'o.csv'))
    assert code == 2 and 'must end in .mcap' in err and files_in(outdir) == set()
    code, err = run(capsys, 'replay', PAPER_BAGS[0], '--arm', PAPER_ARM, '--csv',
                    str(outdir / 'missing' / 'o.csv'))
    assert code == 2 and 'does not exist' in err and files_in(outdir) == set()


def test_check_bad_input(capsys, outdir, tmp_path):
    for argv, words in (
            (['check', str(tmp_path / 'nothere'), '--arm', PAPER_ARM], 'no such file'),
            (['check', PAPER_BAGS[0], '--arm', PAPER_ARM], 'no node output'),
            (['check', PAPER_BAGS[0], '--arm', ROV_ARM], 'no node output'),
            (['check', FETCH_BAG, '--arm', PAPER_ARM], 'no topic /joint_states')):
        assert_bad_input(capsys, outdir, argv, words)


def test_record_and_play_bad_input(capsys, outdir, tmp_path):
    assert_bad_input(capsys, outdir, ['record', '-o', str(outdir / 'r.db3')], 'must end in .mcap')
    assert_bad_input(capsys, outdir, ['play', str(tmp_path / 'nothere.mcap')], 'no such file')
    assert_bad_input(capsys, outdir, ['play', FETCH_BAG], 'no topic /joint_states')
    assert_bad_input(capsys, outdir, ['play', PAPER_BAGS[0], '--rate', '0'], '--rate')


def test_bare_db3_file_is_read_like_its_bag_directory(tmp_path):
    """A bare .db3 (metadata.yaml lost) is still a SQLite3 bag: not an error."""
    from uwarm_manip.bag.replay import replay
    from uwarm_manip.description.arm_file import load_arm
    shutil.copy(os.path.join(ROV_BAGS[1], 'rov_arm_6dof_task.db3'), tmp_path / 'bare.db3')
    arm = load_arm(ROV_ARM)
    replay(str(tmp_path / 'bare.db3'), arm, csv=str(tmp_path / 'a.csv'), jobs=1)
    replay(ROV_BAGS[1], arm, csv=str(tmp_path / 'b.csv'), jobs=1)
    assert (tmp_path / 'a.csv').read_bytes() == (tmp_path / 'b.csv').read_bytes()
