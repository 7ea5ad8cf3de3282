"""Signals during replay and record, in subprocesses: SIGINT (to the process group, as Ctrl-C
sends it), SIGTERM and SIGKILL (to the process alone, as `kill` sends them).

Oracles: the exit codes (130, 143; -9), the folder's listing (no partial file after SIGINT and
SIGTERM, only the killed run's temporaries after SIGKILL, none after the next run), psutil for
worker processes that outlive their parent (none may), and for a recording cut short the bag's
own messages: what `record --recover` keeps is a run of them, byte for byte, in order.
"""
import os
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import psutil
import pytest
import rclpy
from bag_fixtures import PAPER_ARM, PAPER_BAGS, ROOT, files_in

from uwarm_manip.bag.output import write_joint_state_bag
from uwarm_manip.bag.play import BagPlayer, bag_joint_states

ENV = dict(os.environ)     # PYTHONPATH: the package under test (test/conftest.py)
MESSAGES = 30_000


@pytest.fixture(scope='module')
def long_bag(tmp_path_factory):
    """30 000 JointStates of the paper arm: replay takes seconds with --out (MCAP output)."""
    path = tmp_path_factory.mktemp('bag') / 'long.mcap'
    t = np.arange(MESSAGES) * 1e-3
    write_joint_state_bag(str(path), ((10**9 + k * 10**6, ('joint1', 'joint2'),
                                       [np.sin(t[k]), np.cos(t[k])], [0.1, -0.1])
                                      for k in range(MESSAGES)))
    return path


def start(argv, folder, group=False):
    return subprocess.Popen([sys.executable, '-m', 'uwarm_manip.apps.cli', *map(str, argv)],
                            cwd=folder, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=group)


def wait_for(predicate, what, timeout=60.0):
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f'timed out after {timeout} s waiting for {what}')
        time.sleep(0.05)


def workers_of(process):
    try:
        return psutil.Process(process.pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def assert_all_gone(processes, timeout=10.0):
    """No process of `processes` still running (zombies waiting to be reaped count as gone)."""
    def gone(p):
        try:
            return p.status() == psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return True
    wait_for(lambda: all(gone(p) for p in processes), 'the workers to end', timeout)


def replay_mid_run(long_bag, folder, group=False):
    """A replay of the long bag to out.mcap + out.csv with 2 workers, started and let run until
    its workers are busy and its partial output exists; returns (process, workers)."""
    process = start(['replay', long_bag, '--arm', os.path.join(ROOT, PAPER_ARM), '--jobs', '2',
                     '--out', 'out.mcap', '--csv', 'out.csv'], folder, group)
    wait_for(lambda: len(workers_of(process)) >= 2 and any(
        n.startswith('.out.csv.part-') for n in os.listdir(folder)), 'the replay under way')
    time.sleep(0.5)
    assert process.poll() is None, process.communicate()
    return process, workers_of(process)


@pytest.mark.parametrize('signum, code, group', [(signal.SIGINT, 130, True),
                                                  (signal.SIGTERM, 143, False)])
def test_sigint_and_sigterm_stop_replay_cleanly(long_bag, tmp_path, signum, code, group):
    process, workers = replay_mid_run(long_bag, tmp_path, group)
    if group:
        os.killpg(process.pid, signum)
    else:
        process.send_signal(signum)
    _, err = process.communicate(timeout=60)
    assert process.returncode == code, err
    assert 'Traceback' not in err, err
    assert files_in(tmp_path) == set()
    assert_all_gone(workers)


def test_after_sigkill_no_worker_survives_and_the_next_run_is_clean(long_bag, tmp_path):
    process, workers = replay_mid_run(long_bag, tmp_path)
    process.kill()
    process.communicate(timeout=30)
    assert process.returncode == -signal.SIGKILL
    assert_all_gone(workers)                # PR_SET_PDEATHSIG: the kernel ends them
    left = files_in(tmp_path)
    assert left and all(f'-{process.pid}' in name for name in left), left
    rerun = subprocess.run([sys.executable, '-m', 'uwarm_manip.apps.cli', 'replay',
                            str(PAPER_BAGS[0]), '--arm', os.path.join(ROOT, PAPER_ARM),
                            '--out', 'out.mcap', '--csv', 'out.csv'], cwd=tmp_path, env=ENV,
                           capture_output=True, text=True, timeout=120)
    assert rerun.returncode == 0, rerun.stderr
    assert files_in(tmp_path) == {'out.mcap', 'out.csv'}


class Player:
    """Plays a paper-arm bag in a loop into the graph (a context of its own), until stopped."""

    def __enter__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('signals_test_player', context=self.context)
        self.stop = threading.Event()
        self.player = BagPlayer(self.node, PAPER_BAGS[0], rate=10.0, loop=True)
        return self

    def play(self, process):
        assert self.player.wait_for_subscribers(30), \
            process.communicate()[1] if process.poll() is not None else 'no subscriber'
        self.thread = threading.Thread(target=self.player.run, args=(self.stop,), daemon=True)
        self.thread.start()

    def __exit__(self, *exc):
        self.stop.set()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def record(folder):
    return start(['record', '-o', 'rec.mcap', '/joint_states'], folder)


def test_sigterm_finishes_a_recording(tmp_path):
    from rosbags.highlevel import AnyReader
    with Player() as player:
        process = record(tmp_path)
        try:
            player.play(process)
            time.sleep(2.0)
            process.send_signal(signal.SIGTERM)
            out, err = process.communicate(timeout=30)
        finally:
            if process.poll() is None:
                process.kill()
    assert process.returncode == 0, err
    assert files_in(tmp_path) == {'rec.mcap'}
    with AnyReader([tmp_path / 'rec.mcap']) as reader:
        assert reader.message_count > 10
        assert sum(1 for _ in reader.messages()) == reader.message_count


def test_a_recording_killed_outright_is_recovered_with_the_messages_written(tmp_path, capsys):
    """SIGKILL: the file where -o asked, chunks flushed every second but no footer; rosbags
    cannot read it (and the error says how to finish it); `record --recover` makes it a
    valid bag whose JointStates are a run of the played bag's own, byte for byte."""
    from rosbags.highlevel import AnyReader

    from uwarm_manip.apps.cli import main
    with Player() as player:
        process = record(tmp_path)
        try:
            player.play(process)
            time.sleep(3.5)                     # a few flushes (FLUSH_PERIOD_S = 1 s)
            process.kill()
            process.communicate(timeout=30)
        finally:
            if process.poll() is None:
                process.kill()
    target = tmp_path / 'rec.mcap'
    assert target.exists()
    code = main(['replay', str(target), '--arm', PAPER_ARM, '--csv', str(tmp_path / 'x.csv')])
    err = capsys.readouterr().err
    assert code == 2 and f'`uwarm-manip record --recover {target}` finishes it' in err, err
    assert main(['record', '--recover', str(target)]) == 0
    out = capsys.readouterr().out
    assert re.fullmatch(rf'recovered {re.escape(str(target))}: \d+ messages on 1 topics'
                        rf"( \(\d+ of them from the chunk at byte \d+, which the file's end cuts "
                        rf"short\))?\n", out), out
    assert files_in(tmp_path) == {'rec.mcap'}       # the killed run's scratch directory too
    played = [data for _, data in bag_joint_states(PAPER_BAGS[0], '/joint_states')]
    with AnyReader([target]) as reader:
        recorded = [bytes(raw) for _, _, raw in reader.messages()]
        assert [c.topic for c in reader.connections] == ['/joint_states']
        assert reader.connections[0].ext.offered_qos_profiles     # the publisher's QoS kept
    assert len(recorded) > 10
    first = played.index(recorded[0])
    assert recorded == [played[(first + k) % len(played)] for k in range(len(recorded))]
