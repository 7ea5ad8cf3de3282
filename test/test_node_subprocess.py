"""The installed console script `manipulability_monitor` as a separate process, configured by
config/monitor.yaml, seen over DDS (domain isolated by conftest.py); Ctrl-C ends it cleanly.

The scripts are looked for where an install puts them, in a venv (`make venv`) and in a colcon
workspace alike (setup.cfg installs them to lib/uwarm_manip, where `ros2 run` looks)."""
import os
import shutil
import signal
import subprocess
import sys

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from test_node import Probe, spin_until, values_of

from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.files.paths import package_file
from uwarm_manip.model.evaluation import evaluate
from uwarm_manip.ros.topics import OutputConfig, output_topics

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def installed_script(name):
    """Path of the installed console script `name`: on PATH, else beside the running Python (a
    venv's bin, also when the venv is not activated), in <sys.prefix>/lib/uwarm_manip (a venv),
    else in lib/uwarm_manip of the package's ament prefix (a colcon install); None when none of
    them has it."""
    found = shutil.which(name)
    if found:
        return found
    folders = [os.path.dirname(sys.executable), os.path.join(sys.prefix, 'lib', 'uwarm_manip')]
    try:
        from ament_index_python.packages import get_package_prefix
        folders.append(os.path.join(get_package_prefix('uwarm_manip'), 'lib', 'uwarm_manip'))
    except Exception:  # no AMENT_PREFIX_PATH, or the package is not in the ament index
        pass
    for folder in folders:
        candidate = os.path.join(folder, name)
        if os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    return None


def interrupt(process, timeout=15):
    """Ctrl-C (SIGINT) to a console script's `process`; its stderr once it ended (killed, and
    the TimeoutExpired raised, after `timeout` s)."""
    process.send_signal(signal.SIGINT)
    try:
        return process.communicate(timeout=timeout)[1]
    except subprocess.TimeoutExpired:
        process.kill()
        process.communicate()
        raise


def own_current():
    """A water current (m/s) of this process's own, told apart in the diagnostics."""
    return round(0.01 + (os.getpid() % 997) * 1e-5, 8)


SCRIPT = installed_script('manipulability_monitor')
CLI = installed_script('uwarm-manip')
NOT_INSTALLED = ('console script {} not installed: not on PATH, not in {}/bin or lib/uwarm_manip, '
                 'not in the ament index (run make venv, or colcon build and source the workspace)')
needs_script = pytest.mark.skipif(SCRIPT is None,
                                  reason=NOT_INSTALLED.format('manipulability_monitor', sys.prefix))
needs_cli = pytest.mark.skipif(CLI is None, reason=NOT_INSTALLED.format('uwarm-manip', sys.prefix))


@needs_script
@pytest.mark.parametrize('tick_wait,names', [
    ('sleep', {}), ('spin', {'namespace': '/rov', 'node_name': 'arm_monitor'})])
def test_console_script_with_params_file_publishes_over_dds(tick_wait, names, tmp_path):
    """The package's params file (keyed /**) applies under any name: here with rate_hz
    changed, and (second case) under `-r __ns:=/rov -r __node:=arm_monitor`, where every
    output and the input follow the name."""
    arm = load_arm(package_file('config/arms/rov_arm_6dof.yaml'))
    config = OutputConfig.for_arm(arm, **names)
    topics = output_topics(config)
    with open(package_file('config/monitor.yaml'), encoding='utf-8') as f:
        params = f.read()
    assert params.count('rate_hz: 100.0') == 1
    assert params.count('water_current: [0.0, 0.0, 0.0]') == 1
    # a current of this run's own: the answer is told from that of a monitor of another test
    # session that happens to share the DDS domain
    current = [own_current(), 0.0, 0.0]
    (tmp_path / 'monitor.yaml').write_text(
        params.replace('rate_hz: 100.0', 'rate_hz: 37.0').replace(
            'water_current: [0.0, 0.0, 0.0]', f'water_current: {current!r}'))
    remaps = []
    if names:
        remaps = ['-r', f'__ns:={names["namespace"]}', '-r', f'__node:={names["node_name"]}']
    process = subprocess.Popen([SCRIPT, '--ros-args', *remaps, '--params-file',
                                str(tmp_path / 'monitor.yaml'), '-p', f'tick_wait:={tick_wait}'],
                               cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = Probe(topics, context=context,
                  input_prefix=names.get('namespace', ''))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe)
    try:
        spin_until(executor, lambda: probe.connected(topics), timeout=20.0,
                   what='the monitor process\'s topics')
        q = np.array([0.2, -0.5, 0.9, 0.3, -0.4, 0.1])
        qd = np.array([0.3, 0.2, -0.4, 0.1, 0.5, -0.2])
        stamp = (42, 123_000_000)

        expected = evaluate(arm, q, qd, current=current)
        measure = float(expected.media['water'].scaled.measure)

        def answered():
            probe.send(arm.joint_names, q, qd, stamp)   # resend: the first may precede matching
            last = probe.last(f'{config.prefix}/water/scaled/measure')
            return (probe.diagnostics_for(stamp, current) is not None and last is not None
                    and last.data == pytest.approx(measure, rel=1e-9))

        spin_until(executor, answered, timeout=20.0, what='measures from the monitor process')
        values = values_of(probe.diagnostics_for(stamp, current))
        assert float(values['air/shifted/measure']) == pytest.approx(
            float(expected.media['air'].shifted.measure), rel=1e-9)
        assert probe.diagnostics_for(stamp, current).status[0].hardware_id == 'rov_arm_6dof'
        assert probe.diagnostics_for(stamp, current).status[0].name == config.status_name
    finally:
        executor.shutdown()
        probe.destroy_node()
        rclpy.shutdown(context=context)
        stderr = interrupt(process)
    assert process.returncode == 0, stderr
    assert 'Traceback' not in stderr, stderr
    assert f'{config.prefix}: ticks' in stderr, stderr
    assert f'at 37 Hz (tick_wait {tick_wait})' in stderr


@needs_script
def test_console_script_bad_arm_file_is_one_line_error_exit_2():
    process = subprocess.run([SCRIPT, '--ros-args', '-p', 'arm_file:=no/such/arm.yaml'],
                             cwd=ROOT, capture_output=True, text=True, timeout=30)
    assert process.returncode == 2, process.stderr
    assert 'Traceback' not in process.stderr
    assert 'no/such/arm.yaml' in process.stderr


@needs_cli
def test_uwarm_manip_monitor_subcommand_passes_its_options_to_the_node():
    process = subprocess.run([CLI, 'monitor', '--arm', 'no/such/arm.yaml', '--rate', '20'],
                             cwd=ROOT, capture_output=True, text=True, timeout=30)
    assert process.returncode == 2, process.stderr
    assert 'Traceback' not in process.stderr and 'no/such/arm.yaml' in process.stderr
    process = subprocess.run([CLI, 'monitor', '--', '--ros-args', '-p', 'rate_hz:=-3.0'],
                             cwd=ROOT, capture_output=True, text=True, timeout=30)
    assert process.returncode == 2 and 'rate_hz' in process.stderr, process.stderr
