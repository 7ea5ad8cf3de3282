"""The command lines a ROS user types: `manipulability_monitor` with ROS arguments only (its
--help, refused arguments, rcl's params-file and override errors as one line, exit 2), and
`uwarm-manip monitor` exactly as the README shows it (`--ros-args` without `--`, a URDF or xacro
file with its hydrodynamics file), run as separate processes over DDS (isolated by
conftest.py); plus the smaller command-line contracts (--version, pi in --q, negative
durations, paper's default --out)."""
import json
import os
import subprocess
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from test_node import Probe, spin_until, values_of
from test_node_subprocess import CLI, SCRIPT, interrupt, needs_cli, needs_script, own_current

from uwarm_manip.apps.cli import build_parser, main, package_version
from uwarm_manip.description.urdf import load_urdf_arm
from uwarm_manip.files.paths import package_file
from uwarm_manip.model.evaluation import evaluate
from uwarm_manip.ros.parameter_table import PARAMETERS
from uwarm_manip.ros.topics import OutputConfig, output_topics

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(command, *args):
    return subprocess.run([command, *args], cwd=ROOT, capture_output=True, text=True, timeout=60)


def one_line_error(process, *fragments):
    assert process.returncode == 2, process.stderr
    lines = process.stderr.strip().splitlines()
    assert len(lines) == 1 and 'Traceback' not in process.stderr, process.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


@needs_script
def test_node_help_lists_every_parameter_with_its_description():
    process = run(SCRIPT, '--help')
    assert process.returncode == 0, process.stderr
    text = ' '.join(process.stdout.split())
    assert text.startswith('usage: manipulability_monitor')
    for param in PARAMETERS:
        assert f' {param.name} ({param.type}; default ' in text, param.name
        assert ' '.join(param.description.split()) in text, param.name
        assert param.constraints() in text, param.name


def _closed_stdout_run(command, *args):
    """`command args | head -0`, deterministically: stdout is a pipe whose reader is gone."""
    reader, writer = os.pipe()
    os.close(reader)
    try:
        return subprocess.run([command, *args], cwd=ROOT, stdout=writer, stderr=subprocess.PIPE,
                              text=True, timeout=60)
    finally:
        os.close(writer)


@needs_script
@needs_cli
@pytest.mark.parametrize('which, args', [('node', ['--help']), ('cli', ['--help']),
                                         ('cli', ['evaluate', '--help'])])
def test_help_into_a_closed_pipe_is_quiet_and_exits_0(which, args):
    process = _closed_stdout_run(SCRIPT if which == 'node' else CLI, *args)
    assert (process.returncode, process.stderr) == (0, '')


@needs_script
def test_node_refuses_arguments_that_are_not_ros_arguments():
    one_line_error(run(SCRIPT, '--rate', '20'), 'unrecognized argument(s) --rate 20',
                   '--ros-args')
    one_line_error(run(SCRIPT, '--ros-args', '--no-such-ros-flag'),
                   'unknown ROS argument(s) --no-such-ros-flag')


@needs_script
def test_params_file_and_override_errors_are_one_line(tmp_path):
    one_line_error(run(SCRIPT, '--ros-args', '--params-file', str(tmp_path / 'none.yaml')),
                   f'--params-file {tmp_path / "none.yaml"}: no such file')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    rate_hz: [1,\n')
    one_line_error(run(SCRIPT, '--ros-args', '--params-file', str(bad)),
                   f'--params-file {bad}: not a parameter file rcl can read')
    one_line_error(run(SCRIPT, '--ros-args', '-p', 'rate_hz:=[1,'),
                   "parameter override '-p rate_hz:=[1,' cannot be parsed")
    one_line_error(run(SCRIPT, '--ros-args', '-p', 'rate_hz:=fast'), 'rate_hz')


@needs_cli
def test_uwarm_manip_monitor_takes_ros_args_and_a_xacro_urdf(tmp_path):
    """`uwarm-manip monitor --urdf ARM.xacro --hydro H --ros-args -r __ns:=/rov -p ...` (no
    `--`): the node runs the URDF arm, in /rov, at the overridden rate."""
    urdf, hydro = package_file('config/urdf/paper_2link.urdf'), 'config/urdf/paper_2link_hydro.yaml'
    with open(urdf, encoding='utf-8') as f:
        text = f.read()
    xacro = tmp_path / 'arm.urdf.xacro'
    xacro.write_text(text.replace('<robot ', '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" ',
                                  1))
    arm = load_urdf_arm(urdf, package_file(hydro))
    config = OutputConfig.for_arm(arm, namespace='/rov')
    current = [own_current(), 0.0, 0.0]          # told apart from another session's monitor
    process = subprocess.Popen([CLI, 'monitor', '--urdf', str(xacro), '--hydro', hydro,
                                '--ros-args', '-r', '__ns:=/rov', '-p', 'rate_hz:=37.0',
                                '-p', f'water_current:={current!r}'],
                               cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    topics = output_topics(config)
    probe = Probe(topics, context=context, input_prefix='/rov')
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe)
    stamp = (12, 0)
    try:
        spin_until(executor, lambda: probe.connected(topics), timeout=30.0,
                   what='the monitor\'s topics in /rov')

        def answered():
            probe.send(arm.joint_names, [0.3, 0.4], [0.1, -0.2], stamp)
            return probe.diagnostics_for(stamp, current) is not None

        spin_until(executor, answered, timeout=20.0, what='diagnostics from the monitor')
        values = values_of(probe.diagnostics_for(stamp, current))
        expected = evaluate(arm, [0.3, 0.4], [0.1, -0.2], current=current)
        assert float(values['water/scaled/measure']) == pytest.approx(
            float(expected.media['water'].scaled.measure), rel=1e-9)
        assert probe.diagnostics_for(stamp, current).status[0].name == config.status_name
    finally:
        executor.shutdown()
        probe.destroy_node()
        rclpy.shutdown(context=context)
        stderr = interrupt(process)
    assert process.returncode == 0, stderr
    assert 'at 37 Hz' in stderr and 'parameter robot_description' in stderr, stderr


@needs_script
@pytest.mark.parametrize('override', ['imu_topic:=//x', 'imu_topic:=~~', 'imu_topic:=1abc',
                                      'odometry_topic:=/odom/', "base_frame:='a b'",
                                      'imu_mount:=[1e300,0.0,0.0,0.0,0.0,0.0]'])
def test_bad_topic_names_frames_and_mounts_at_start_up_are_one_line(override):
    """Issue 25 item 7: an invalid topic name was an RCLError traceback, exit 1."""
    name = override.split(':=')[0]
    one_line_error(run(SCRIPT, '--ros-args', '-p', override), f'error: {name}: ')


@needs_script
def test_a_misspelt_parameter_and_a_file_for_another_node_are_warned_about(tmp_path):
    """Issue 23: `rate_hzz: 100.0` in a params file and a file keyed for another node were
    ignored in silence."""
    mine = tmp_path / 'mine.yaml'
    mine.write_text('/**:\n  ros__parameters:\n    rate_hzz: 100.0\n')
    other = tmp_path / 'other.yaml'
    other.write_text('/arm_monitor:\n  ros__parameters:\n    rate_hz: 10.0\n')
    process = subprocess.Popen([SCRIPT, '--ros-args', '--params-file', str(mine),
                                '--params-file', str(other)], cwd=ROOT, text=True,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    time.sleep(4.0)
    stderr = interrupt(process)
    assert "parameter 'rate_hzz'" in stderr and "did you mean 'rate_hz'?" in stderr, stderr
    assert f'--params-file {other}: no entry for this node /manipulability_monitor' in stderr
    assert str(mine) + ':' not in stderr, stderr


@needs_cli
def test_uwarm_manip_monitor_argument_errors_are_one_line():
    one_line_error(run(CLI, 'monitor', '--urdf', 'config/urdf/paper_2link.urdf'),
                   '--urdf needs --hydro FILE')
    one_line_error(run(CLI, 'monitor', '--arm', 'config/arms/paper_2link.yaml', '--urdf',
                       'config/urdf/paper_2link.urdf', '--hydro', 'x.yaml'),
                   'give --arm or --urdf, not both')
    one_line_error(run(CLI, 'monitor', '--params-file', 'no/such.yaml'),
                   '--params-file no/such.yaml: no such file')
    one_line_error(run(CLI, 'monitor', '--ros-args', '-p', 'rate_hz:=-3.0'), 'rate_hz')


def test_version_is_the_installed_package_version(capsys):
    from importlib.metadata import version
    with pytest.raises(SystemExit) as exit_info:
        main(['--version'])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f'uwarm-manip {version("uwarm_manip")}'
    assert package_version() == version('uwarm_manip')


def test_joint_values_take_expressions_of_pi_as_arm_files_do(capsys):
    arm = 'config/arms/paper_2link.yaml'
    assert main(['evaluate', '--arm', arm, '--q', '-pi/2,pi/4', '--qd', '0,pi/8', '--json']) == 0
    symbolic = json.loads(capsys.readouterr().out)
    assert main(['evaluate', '--arm', arm, '--q', f'{-1.5707963267948966!r},0.7853981633974483',
                 '--qd', '0,0.39269908169872414', '--json']) == 0
    assert json.loads(capsys.readouterr().out) == symbolic
    assert main(['evaluate', '--arm', arm, '--q', 'pi/x,0', '--qd', '0,0']) == 2
    assert 'expressions of pi' in capsys.readouterr().err


@pytest.mark.parametrize('args,message', [
    (['play', 'bags/paper_2link_sweep_qd_0_0.mcap', '--wait', '-1'], '--wait: must be'),
    (['record', '-o', 'unused.mcap', '--duration', '-0.5'], '--duration: must be'),
])
def test_negative_durations_are_refused(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


def test_paper_writes_to_out_paper_by_default(capsys):
    args = build_parser().parse_args(['paper'])
    assert args.out == os.path.join('out', 'paper')
    with pytest.raises(SystemExit):
        build_parser().parse_args(['paper', '--help'])
    assert 'default: out/paper' in capsys.readouterr().out


def test_a_yaml_syntax_error_is_one_line(tmp_path, capsys):
    bad = tmp_path / 'arm.yaml'
    bad.write_text('arm: {name: x\nlinks: [\n')
    assert main(['evaluate', '--arm', str(bad), '--q', '0', '--qd', '0']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f'{bad}: not valid YAML' in err[0], err
