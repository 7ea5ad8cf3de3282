"""The installed console script `manipulability_monitor` as a separate process, configured by
config/monitor.yaml, seen over DDS (domain isolated by conftest.py); Ctrl-C ends it cleanly."""
import os
import signal
import subprocess

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

from test_node import PREFIX, Probe, spin_until, values_of

from uwarm_manip.arm_file import load_arm
from uwarm_manip.model.evaluation import evaluate
from uwarm_manip.paths import package_file
from uwarm_manip.ros.messages import DIAGNOSTICS_TOPIC, OutputConfig, output_topics

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = os.path.join(ROOT, '.venv', 'bin', 'manipulability_monitor')


@pytest.mark.skipif(not os.path.exists(SCRIPT), reason='console script not installed (make venv)')
@pytest.mark.parametrize('tick_wait', ['sleep', 'spin'])
def test_console_script_with_params_file_publishes_over_dds(tick_wait):
    arm = load_arm(package_file('config/arms/rov_arm_6dof.yaml'))
    topics = output_topics(OutputConfig.for_arm(arm))
    process = subprocess.Popen([SCRIPT, '--ros-args', '--params-file', 'config/monitor.yaml',
                                '-p', f'tick_wait:={tick_wait}'],
                               cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = Probe(topics, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe)
    try:
        spin_until(executor, lambda: probe.connected(topics), timeout=20.0,
                   what='the monitor process\'s topics')
        q = np.array([0.2, -0.5, 0.9, 0.3, -0.4, 0.1])
        qd = np.array([0.3, 0.2, -0.4, 0.1, 0.5, -0.2])
        stamp = (42, 123_000_000)

        def answered():
            probe.send(arm.joint_names, q, qd, stamp)   # resend: the first may precede matching
            return (probe.diagnostics_for(stamp) is not None
                    and probe.last(f'{PREFIX}/water/scaled/measure') is not None)

        spin_until(executor, answered, timeout=20.0, what='measures from the monitor process')
        expected = evaluate(arm, q, qd)
        got = probe.last(f'{PREFIX}/water/scaled/measure').data
        assert got == pytest.approx(float(expected.media['water'].scaled.measure), rel=1e-9)
        values = values_of(probe.diagnostics_for(stamp))
        assert float(values['air/shifted/measure']) == pytest.approx(
            float(expected.media['air'].shifted.measure), rel=1e-9)
        assert probe.diagnostics_for(stamp).status[0].hardware_id == 'rov_arm_6dof'
    finally:
        executor.shutdown()
        probe.destroy_node()
        rclpy.shutdown(context=context)
        process.send_signal(signal.SIGINT)
        try:
            _, stderr = process.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            _, stderr = process.communicate()
            raise
    assert process.returncode == 0, stderr
    assert 'Traceback' not in stderr, stderr
    assert 'manipulability_monitor: ticks' in stderr
    assert f'(tick_wait {tick_wait})' in stderr


def test_console_script_bad_arm_file_is_one_line_error_exit_2():
    process = subprocess.run([SCRIPT, '--ros-args', '-p', 'arm_file:=no/such/arm.yaml'],
                             cwd=ROOT, capture_output=True, text=True, timeout=30)
    assert process.returncode == 2, process.stderr
    assert 'Traceback' not in process.stderr
    assert 'no/such/arm.yaml' in process.stderr


def test_uwarm_manip_monitor_subcommand_passes_its_options_to_the_node():
    script = os.path.join(ROOT, '.venv', 'bin', 'uwarm-manip')
    process = subprocess.run([script, 'monitor', '--arm', 'no/such/arm.yaml', '--rate', '20'],
                             cwd=ROOT, capture_output=True, text=True, timeout=30)
    assert process.returncode == 2, process.stderr
    assert 'Traceback' not in process.stderr and 'no/such/arm.yaml' in process.stderr
    process = subprocess.run([script, 'monitor', '--', '--ros-args', '-p', 'rate_hz:=-3.0'],
                             cwd=ROOT, capture_output=True, text=True, timeout=30)
    assert process.returncode == 2 and 'rate_hz' in process.stderr, process.stderr
