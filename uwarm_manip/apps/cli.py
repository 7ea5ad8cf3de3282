"""The `uwarm-manip` command line: every sub-command's arguments and handlers are here; the
work is done by the modules they call.

The ROS node and the bag tools (rclpy, rosbags) are imported inside their handlers, on purpose:
loading them costs about half a second, which `evaluate`, `paper` and `hydro-from-urdf` do not
need to pay. Everything else is imported here.

Exit codes: 0 success, 1 a check failed (e.g. `check` above tolerance), 2 bad input, 130
Ctrl-C, 143 SIGTERM (handled as Ctrl-C is: outputs in progress are removed).
"""
import argparse
import json
import math
import os
import re
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np

from ..description.arm_file import load_arm
from ..description.errors import DescriptionError
from ..description.file_reader import evaluate_expression
from ..description.hydro_from_geometry import hydro_from_geometry
from ..description.hydro_from_urdf import hydro_from_urdf
from ..description.plausibility import check_dh_arm
from ..description.urdf import load_urdf_arm
from ..description.urdf_reader import description_text
from ..description.xacro_files import parse_xacro_args
from ..files.atomic import AtomicOutputs, output_problem
from ..files.paths import absolute, exists, is_dir, is_file, package_file, resolve_user_path
from ..files.pipes import stdout_closed
from ..model.errors import ModelError, StateError
from ..model.evaluation import evaluate
from .demo import run_demo
from .errors import UsageError
from .paper import run_paper
from .paper_sweep import NotPaperArm
from .report import evaluation_to_dict, format_table


def _floats(text, what):
    """Comma-separated numbers, each a number or an expression of pi as in arm files
    (`pi/2`, `-pi/4`)."""
    try:
        values = [evaluate_expression(v.strip()) for v in text.split(',') if v.strip() != '']
    except ValueError:
        raise UsageError(f'{what}: expected comma-separated numbers or expressions of pi '
                         f'(e.g. pi/2), got {text!r}') from None
    if not values:
        raise UsageError(f'{what}: expected comma-separated numbers, got {text!r}')
    if not all(math.isfinite(v) for v in values):
        raise UsageError(f'{what}: expected finite numbers, got {text!r}')
    return values


# A value like '-0.4,1.1' (a number list starting with a minus): argparse takes it for an
# option, so `--q -0.4,1.1` is rewritten to `--q=-0.4,1.1` before parsing.
_NEGATIVE_LIST = re.compile(r'^-(\d|\.\d|pi\b)[^,]*(,|$)')


def _attach_negative_lists(argv):
    out: list[str] = []
    for k, token in enumerate(argv):
        if token in ('--', '--ros-args'):          # pass-through arguments stay untouched
            return out + list(argv[k:])
        if out and out[-1].startswith('--') and '=' not in out[-1] \
                and _NEGATIVE_LIST.match(token):
            out[-1] = f'{out[-1]}={token}'
        else:
            out.append(token)
    return out


def add_current_argument(parser):
    """`--current X,Y,Z`; read it back with `_current`."""
    parser.add_argument('--current', metavar='X,Y,Z',
                        help='water velocity in the base frame, m/s (default: the arm file\'s)')


def _vector_option(text, option, names):
    """A comma-separated vector option (`names` says what the values are) as floats, or None
    when not given."""
    if text is None:
        return None
    values = _floats(text, option)
    if len(values) != len(names.split(',')):
        raise UsageError(f'{option}: expected {len(names.split(","))} values ({names}), '
                         f'got {len(values)}')
    return values


def add_vehicle_arguments(parser):
    """The vehicle topics of a bag (docs/bags.md, "A moving vehicle"); read back with
    `_vehicle_topics`."""
    from ..inputs.vehicle import DEFAULT_CUTOFF_HZ, DEFAULT_TIMEOUT_S
    group = parser.add_argument_group('a moving vehicle (arm base frame; default: a still base)')
    group.add_argument('--imu-topic', default='', metavar='TOPIC',
                       help='sensor_msgs/Imu topic: attitude (gravity), angular velocity, '
                            'specific force')
    group.add_argument('--odometry-topic', default='', metavar='TOPIC',
                       help='nav_msgs/Odometry topic: twist in child_frame_id (REP 105)')
    for kind in ('imu', 'odometry'):
        group.add_argument(f'--{kind}-mount', metavar='X,Y,Z,R,P,Y',
                           help=f'pose of the arm base in the {kind} frame, m and rad (default: '
                                f'from the URDF by the message frame; identity for the base '
                                f'frame itself)')
    group.add_argument('--vehicle-cutoff', type=float, default=DEFAULT_CUTOFF_HZ, metavar='HZ',
                       help=f'low-pass cutoff of the base accelerations (default '
                            f'{DEFAULT_CUTOFF_HZ:g} Hz; 0: no filter)')
    group.add_argument('--vehicle-timeout', type=float, default=DEFAULT_TIMEOUT_S, metavar='S',
                       help=f'an input older than this is stale (default {DEFAULT_TIMEOUT_S:g} s)')


def _vehicle_topics(args):
    """The VehicleTopics of the vehicle options (None when no vehicle topic is given)."""
    from ..bag.vehicle import VehicleTopics
    from ..inputs.vehicle import Mount
    if not (args.imu_topic or args.odometry_topic):
        return None
    mounts = {}
    for kind in ('imu', 'odometry'):
        pose = _vector_option(getattr(args, f'{kind}_mount'), f'--{kind}-mount',
                              'x,y,z m,roll,pitch,yaw rad')
        mounts[kind] = None if pose is None else Mount.from_xyz_rpy(pose[:3], pose[3:])
    if not args.vehicle_cutoff >= 0.0:
        raise UsageError(f'--vehicle-cutoff: must be >= 0 Hz, got {args.vehicle_cutoff}')
    if not args.vehicle_timeout > 0.0:
        raise UsageError(f'--vehicle-timeout: must be > 0 s, got {args.vehicle_timeout}')
    return VehicleTopics(args.imu_topic, args.odometry_topic, mounts['imu'],
                         mounts['odometry'], args.vehicle_cutoff, args.vehicle_timeout)


def _current(args):
    """--current X,Y,Z as three floats (m/s, base frame), or None when not given."""
    return _vector_option(args.current, '--current', 'x,y,z m/s')


def _input_path(path):
    """A file named on the command line: as given when it exists (relative to the working
    directory), else looked up among the package's files (e.g. config/arms/paper_2link.yaml)."""
    return path if path is None or exists(path) else resolve_user_path(path)


def _load_arm(args):
    try:
        arm = load_arm(_input_path(args.arm))
    except DescriptionError as exc:
        raise UsageError(str(exc)) from None
    check_dh_arm(arm, warning_printer(getattr(args, 'command', 'arm')))
    return arm


def add_arm_arguments(parser):
    """The arm of a sub-command: `--arm FILE` (D-H arm file) or `--urdf FILE --hydro FILE`
    [`--base-link L`] [`--tip-link L`]. Read them back with `load_arm_from_args`."""
    group = parser.add_argument_group('arm', 'give --arm FILE, or --urdf FILE with --hydro FILE')
    group.add_argument('--arm', help='arm file (YAML, D-H; see README "Arm files")')
    group.add_argument('--urdf', help='URDF file instead of --arm (docs/urdf.md); needs --hydro')
    group.add_argument('--hydro', help='hydrodynamics file (YAML) of the --urdf arm, keyed by '
                                       'URDF link name')
    group.add_argument('--base-link', help="first link of the --urdf chain (default: the hydro "
                                           "file's chain.base_link, else the URDF root)")
    group.add_argument('--tip-link', help="end-effector link of the --urdf chain (default: the "
                                          "hydro file's chain.tip_link, else the only leaf)")
    group.add_argument('--strict', action='store_true',
                       help='make the --urdf reader\'s warnings (elements and attributes that '
                            'urdfdom ignores, identical duplicates) errors')
    add_xacro_arguments(group)


def add_xacro_arguments(parser):
    """--xacro-arg NAME:=VALUE and --package-path DIR (both repeatable) for a .xacro file."""
    parser.add_argument('--xacro-arg', action='append', default=[], metavar='NAME:=VALUE',
                        help='argument of a .xacro description (repeatable)')
    parser.add_argument('--package-path', action='append', default=[], metavar='DIR',
                        help='a package (folder with package.xml) or a folder of packages for '
                             '$(find pkg) in a .xacro description, before the ament index '
                             '(repeatable)')


def xacro_options(args):
    """(xacro_args, package_paths) of `add_xacro_arguments`; bad NAME:=VALUE raise UsageError."""
    try:
        return parse_xacro_args(args.xacro_arg), tuple(args.package_path)
    except DescriptionError as exc:
        raise UsageError(str(exc)) from None


def warning_printer(command):
    """The `warn` of a sub-command: one `uwarm-manip <command>: warning: ...` line on stderr."""
    def warn(message):
        print(f'uwarm-manip {command}: warning: {message}', file=sys.stderr)
    return warn


def load_arm_from_args(args):
    """The `Arm` selected by the `add_arm_arguments` options; bad files raise UsageError,
    warnings are printed to stderr."""
    if getattr(args, 'urdf', None) is None:
        for option in ('hydro', 'base_link', 'tip_link'):
            if getattr(args, option, None) is not None:
                raise UsageError(f'--{option.replace("_", "-")} goes with --urdf')
        for option in ('strict', 'xacro_arg', 'package_path'):
            if getattr(args, option, None):
                raise UsageError(f'--{option.replace("_", "-")} goes with --urdf')
        if getattr(args, 'arm', None) is None:
            raise UsageError('give --arm FILE, or --urdf FILE --hydro FILE')
        return _load_arm(args)
    if args.arm is not None:
        raise UsageError('give --arm or --urdf, not both')
    if args.hydro is None:
        raise UsageError('--urdf needs --hydro FILE (the water data a URDF has no place for)')
    xacro_args, package_paths = xacro_options(args)
    try:
        return load_urdf_arm(_input_path(args.urdf), _input_path(args.hydro), args.base_link,
                             args.tip_link, warn=warning_printer(getattr(args, 'command', 'arm')),
                             strict=args.strict, xacro_args=xacro_args,
                             package_paths=package_paths)
    except DescriptionError as exc:
        raise UsageError(str(exc)) from None


def cmd_evaluate(args):
    arm = load_arm_from_args(args)
    q, qd = _floats(args.q, '--q'), _floats(args.qd, '--qd')
    for name, values in (('--q', q), ('--qd', qd)):
        if len(values) != arm.dof:
            raise UsageError(f'{name}: arm {arm.name} has {arm.dof} joints '
                             f'({", ".join(arm.joint_names)}), got {len(values)} values')
    try:
        result = evaluate(arm, np.array(q), np.array(qd), current=_current(args),
                          gravity=_vector_option(args.gravity, '--gravity', 'x,y,z m/s^2'),
                          base_twist=_vector_option(args.base_twist, '--base-twist',
                                                    'vx,vy,vz m/s,wx,wy,wz rad/s'),
                          base_accel=_vector_option(args.base_accel, '--base-accel',
                                                    'ax,ay,az m/s^2,alx,aly,alz rad/s^2'),
                          drag=args.drag)
    except StateError as exc:           # '<input>: <problem>' or '<input> holds ...'
        raise UsageError(_state_problem(str(exc))) from None
    if args.json:
        print(json.dumps(evaluation_to_dict(result)))
    else:
        print(format_table(result, arm.name))
    return 0


# The evaluate() inputs the core names in its StateErrors, and the options that give them.
EVALUATE_INPUTS = {'q': '--q', 'qd': '--qd', 'current': '--current', 'gravity': '--gravity',
                   'base_twist': '--base-twist', 'base_accel': '--base-accel',
                   'drag': '--drag'}


def _state_problem(message):
    """A StateError's message with the option that carried the offending input in front
    (`q holds 1e+155, ...` -> `--q: q holds 1e+155, ...`)."""
    name = re.match(r'\w+', message)
    option = name and EVALUATE_INPUTS.get(name.group())
    return f'{option}: {message}' if option else message


def cmd_demo(args):
    if args.live and args.real:
        raise UsageError('give --live or --real, not both')
    try:
        return run_demo(args.out, live=args.live, real=args.real,
                        warn=warning_printer(args.command))
    except DescriptionError as exc:
        raise UsageError(str(exc)) from None


def cmd_paper(args):
    if exists(args.out) and not is_dir(args.out):
        raise UsageError(f'--out: {args.out} exists and is not a directory')
    arm = _load_arm(args)
    try:
        run_paper(args.out, arm)
    except NotPaperArm as exc:
        raise UsageError(f'--arm {args.arm}: {exc}') from None
    except OSError as exc:
        raise UsageError(f'--out {args.out}: {exc.strerror or exc}') from None
    return 0


def _urdf_parameters(args):
    """The URDF route's node parameters for `monitor --urdf FILE --hydro FILE`: the file
    (xacro expanded) checked as the other commands check it, then its XML as
    robot_description."""
    from rclpy.parameter import Parameter
    if args.urdf is None:
        for option in ('hydro', 'base_link', 'tip_link'):
            if getattr(args, option) is not None:
                raise UsageError(f'--{option.replace("_", "-")} goes with --urdf')
        for option in ('strict', 'xacro_arg', 'package_path'):
            if getattr(args, option):
                raise UsageError(f'--{option.replace("_", "-")} goes with --urdf')
        return []
    if args.arm is not None:
        raise UsageError('give --arm or --urdf, not both')
    load_arm_from_args(args)                      # every problem now, naming the files
    xacro_args, package_paths = xacro_options(args)
    try:
        xml = description_text(_input_path(args.urdf), warning_printer(args.command),
                               xacro_args, package_paths)
    except DescriptionError as exc:
        raise UsageError(str(exc)) from None
    values = {'robot_description': xml, 'hydrodynamics_file': str(absolute(
        _input_path(args.hydro))), 'strict_description': bool(args.strict)}
    values.update((name, getattr(args, name)) for name in ('base_link', 'tip_link')
                  if getattr(args, name) is not None)
    return [Parameter(name, value=value) for name, value in values.items()]


def cmd_monitor(args):
    from ..ros.node import main as node_main
    if args.rate is not None and not (math.isfinite(args.rate) and args.rate > 0.0):
        raise UsageError(f'--rate: must be a positive number of Hz, got {args.rate}')
    overrides = _urdf_parameters(args)
    params_file = args.params_file or package_file('config/monitor.yaml')
    if args.params_file is not None and not is_file(_input_path(params_file)):
        raise UsageError(f'--params-file {params_file}: no such file')
    ros_args = ['--ros-args', '--params-file', str(absolute(_input_path(params_file)))]
    if args.arm is not None:
        ros_args += ['-p', f'arm_file:={args.arm}']
    if args.rate is not None:
        ros_args += ['-p', f'rate_hz:={args.rate}']
    extra = args.ros_args[1:] if args.ros_args[:1] == ['--'] else args.ros_args
    return node_main(['uwarm-manip monitor'] + ros_args + extra, parameter_overrides=overrides)


def cmd_hydro_from_urdf(args):
    xacro_args, package_paths = xacro_options(args)
    problem = args.output and output_problem(args.output, [_input_path(args.file)])
    if problem:
        raise UsageError(f'-o {args.output}: {problem}')
    command = ' '.join(['uwarm-manip hydro-from-urdf', args.file]
                       + [f'--xacro-arg {a}' for a in args.xacro_arg]
                       + [f'--package-path {p}' for p in args.package_path])
    translate = hydro_from_geometry if args.from_geometry else hydro_from_urdf
    if args.from_geometry:
        command = command.replace('hydro-from-urdf', 'hydro-from-urdf --from-geometry', 1)
    try:
        text = translate(_input_path(args.file), warn=warning_printer(args.command),
                         xacro_args=xacro_args, package_paths=package_paths, command=command)
    except DescriptionError as exc:
        raise UsageError(str(exc)) from None
    if args.output is None:
        sys.stdout.write(text)
        return 0
    try:
        with AtomicOutputs() as outputs, Path(outputs.add(args.output)).open('w') as stream:
            stream.write(text)
    except OSError as exc:
        raise UsageError(f'-o {args.output}: {exc.strerror or exc}') from None
    notes = ('every estimate marked CHECK' if args.from_geometry
             else 'its "implausible" and "not represented" notes')
    print(f'wrote {args.output}: review {notes}', file=sys.stderr)
    return 0


def _bag_command(handler):
    """A bag sub-command: its arm and --current parsed here, then `handler(args)`; a BagError
    (bad bag input) is a usage error."""
    def run(args):
        from ..bag.errors import BagError
        if hasattr(args, 'urdf'):
            args.arm_model = load_arm_from_args(args)
        if getattr(args, 'current', None) is not None:
            args.current = tuple(_current(args))
        try:
            return handler(args)
        except BagError as exc:
            raise UsageError(str(exc)) from None
    return run


def _arm_inputs(args):
    """The description files a sub-command read (--arm, --urdf, --hydro), which no output of
    it may overwrite."""
    return [_input_path(getattr(args, option, None)) for option in ('arm', 'urdf', 'hydro')
            if getattr(args, option, None)]


def cmd_replay(args):
    from ..bag.replay import replay
    if not (args.out or args.csv or args.plot):
        print('uwarm-manip replay: no --out, --csv or --plot given: evaluating only',
              file=sys.stderr)
    summary = replay(args.bag, args.arm_model, topic=args.topic, out=args.out, csv=args.csv,
                     plot=args.plot, every=args.every, current=args.current, jobs=args.jobs,
                     inputs=_arm_inputs(args), vehicle=_vehicle_topics(args),
                     plan_topic=args.plan_topic)
    print(f'replayed {summary.samples} samples of {args.bag} in {summary.seconds:.2f} s '
          f'({summary.rate:,.0f} samples/s)' + (f', {summary.rejected} rejected'
                                                  if summary.rejected else ''))
    for path in summary.outputs:
        print(f'wrote {path}')
    _print_plans(args.plan_topic, summary.plans)
    return 0


def _print_plans(topic, plans):
    """The plans recorded on --plan-topic, one line each after a count (replay, issue 22)."""
    if topic is None:
        return
    infeasible = sum(p.infeasible for p in plans)
    print(f'{len(plans)} plans on {topic}, {infeasible} not feasible in water (or refused)')
    for plan in plans:
        print(f'  {plan.line()}')


def cmd_check(args):
    from ..bag.check import check
    from ..bag.errors import BagOptionError
    from ..ros.topics import OutputConfig
    arm = args.arm_model
    if not args.tol >= 0.0:
        raise BagOptionError(f'--tol: must be >= 0, got {args.tol}')
    try:
        config = OutputConfig.for_arm(arm, node_name=args.node, namespace=args.namespace)
    except ValueError as exc:
        raise BagOptionError(str(exc)) from None
    report = check(args.bag, arm, topic=args.topic, config=config,
                   vehicle=_vehicle_topics(args))
    for line in report.lines(args.tol):
        print(line)
    return 1 if report.failed(args.tol) else 0


def cmd_review(args):
    from .review import print_result, run_review
    from .review_summary import parse_thresholds
    result = run_review(args.bags, args.arm_model, args.out_dir, topic=args.topic,
                        scheduler=args.scheduler, workers=args.workers,
                        thresholds=parse_thresholds(args.threshold), fail_fast=args.fail_fast,
                        current=args.current, messages_per_range=args.split,
                        report_plots=args.report_plots, vehicle=_vehicle_topics(args),
                        plan_topic=args.plan_topic)
    print_result(result)
    return 1 if result.failed else 0


def add_review_parser(sub):
    """review (docs/bags.md)."""
    from .review import DEFAULT_MESSAGES_PER_RANGE, REPORT_PLOTS
    p = sub.add_parser('review', help='every bag of an archive through the model on Dask: '
                       'Parquet tables, a summary and an HTML report',
                       description='Evaluate every JointState of every bag under BAG_OR_DIR_OR_'
                                   'GLOB on a Dask cluster (embedded by default) and write per '
                                   'bag DIR/<bag>.parquet (the replay --csv columns) and .png, '
                                   'and DIR/summary.csv, summary.parquet and report.html. Bags '
                                   'whose inputs did not change since the last run into DIR are '
                                   'not evaluated again. Exit 1 when a bag failed.')
    p.add_argument('bags', nargs='+', metavar='BAG_OR_DIR_OR_GLOB',
                   help='bags (rosbag2 folders, .mcap, .db3, ROS 1 .bag), folders searched for '
                        'them, or glob patterns (quoted; ** for any depth)')
    add_arm_arguments(p)
    p.add_argument('--out-dir', required=True, metavar='DIR', help='output folder (created if '
                   'missing; on a cluster, seen by every worker at the same path)')
    p.add_argument('--topic', default='/joint_states', help='JointState topic (default '
                                                            '/joint_states)')
    add_current_argument(p)
    p.add_argument('--scheduler', metavar='ADDRESS', help='a running Dask scheduler, e.g. '
                   'tcp://HOST:8786 (default: an embedded LocalCluster)')
    p.add_argument('--workers', type=int, metavar='N', help='worker processes of the embedded '
                   'cluster (default: the usable cores)')
    p.add_argument('--threshold', action='append', default=[], metavar='KEY=VALUE',
                   help='count the seconds with KEY (a replay --csv measure column) below VALUE '
                        '(repeatable; default water/capability/guaranteed_acceleration=0; the '
                        'first also picks each dive\'s worst moment)')
    p.add_argument('--fail-fast', action='store_true',
                   help='stop at the first bag that fails (default: report it and go on)')
    p.add_argument('--split', type=int, default=DEFAULT_MESSAGES_PER_RANGE, metavar='M',
                   help=f'messages per task: longer bags are split into time ranges (default '
                        f'{DEFAULT_MESSAGES_PER_RANGE})')
    p.add_argument('--report-plots', type=int, default=REPORT_PLOTS, metavar='K',
                   help=f'plot the K worst dives in report.html (default {REPORT_PLOTS})')
    add_vehicle_arguments(p)
    add_plan_topic_argument(p)
    p.set_defaults(func=_bag_command(cmd_review))


def _spin_in_thread(node):
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    return executor, thread


def _seconds(value, option):
    """A duration option (s): None, or a finite number >= 0."""
    if value is not None and not (math.isfinite(value) and value >= 0.0):
        raise UsageError(f'{option}: must be a number of seconds >= 0, got {value:g}')
    return value


def cmd_play(args):
    import rclpy

    from ..bag.play import BagPlayer
    from ..bag.remap import rcl_arguments
    _seconds(args.wait, '--wait')
    if args.subscribers is not None and args.subscribers < 1:
        raise UsageError(f'--subscribers: must be at least 1, got {args.subscribers}')
    rclpy.init(args=_bag_rcl_arguments('play', rcl_arguments(args.remap, args.ros_args)))
    node = rclpy.create_node('uwarm_bag_play')
    try:
        player = BagPlayer(node, args.bag, topic=args.topic, rate=args.rate, loop=args.loop,
                           clock_hz=args.clock, imu_topic=args.imu_topic,
                           odometry_topic=args.odometry_topic)
        if not player.wait_for_subscribers(args.wait, count=args.subscribers) and \
                args.subscribers:
            print(f'uwarm-manip play: warning: fewer than {args.subscribers} subscriptions '
                  f'after {args.wait:g} s, playing anyway', file=sys.stderr)
        count = player.run()
        others = ''.join(f', {n} on {name}' for name, n in player.published.items()
                         if name != player.publisher.topic_name)
        print(f'published {count} JointState messages on {player.publisher.topic_name}{others}')
        return 0
    except KeyboardInterrupt:
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def cmd_record(args):
    from ..bag.errors import BagOutputError
    from ..bag.output import FLUSH_PERIOD_S, RecordingWriter, check_mcap_target, recover_mcap
    if args.recover:
        if args.output or args.topics or args.duration is not None or args.remap \
                or args.ros_args:
            raise UsageError('--recover FILE takes no -o, topics, --duration or remaps')
        salvage, counts = recover_mcap(args.recover)
        torn = (f' ({salvage.torn_chunk_messages} of them from the chunk at byte '
                f'{salvage.cut_at}, which the file\'s end cuts short)'
                if salvage.torn_chunk_messages else '')
        print(f'recovered {args.recover}: {sum(counts.values())} messages on {len(counts)} '
              f'topics{torn}')
        return 0
    if args.output is None:
        raise UsageError('give -o OUT.mcap (or --recover FILE)')
    _seconds(args.duration, '--duration')
    check_mcap_target(args.output, '-o')
    if os.path.lexists(args.output):
        raise BagOutputError(f'-o {args.output}: exists; record does not overwrite a file (a '
                             f'recording cut short? `uwarm-manip record --recover '
                             f'{args.output}` finishes it)')
    import rclpy

    from ..bag.record import Recorder
    from ..bag.remap import split_topic_rules
    remaps, rcl_args = split_topic_rules(args.remap, args.ros_args)
    rcl_args = _bag_rcl_arguments('record', rcl_args)
    stop = threading.Event()
    rclpy.init(args=rcl_args, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    node = rclpy.create_node('uwarm_bag_record')
    try:
        with AtomicOutputs() as outputs:
            # written where asked as it comes, flushed every FLUSH_PERIOD_S: a recording
            # killed outright keeps what was flushed (`record --recover` finishes the file)
            writer = RecordingWriter(args.output, outputs.scratch(args.output))
            executor = thread = None
            try:
                recorder = Recorder(node, writer, args.topics, remaps)
                executor, thread = _spin_in_thread(node)
                print(f'recording {", ".join(args.topics) or "all topics"} to {args.output} '
                      f'(Ctrl-C to stop)', file=sys.stderr)
                end = None if args.duration is None else time.monotonic() + args.duration
                while not stop.wait(FLUSH_PERIOD_S / 4):
                    writer.flush_if_due()
                    if end is not None and time.monotonic() >= end:
                        break
                recorder.stop()
            finally:                    # finish the file with what came, whatever happened
                if executor is not None:
                    executor.shutdown()
                if thread is not None:
                    thread.join(timeout=2.0)
                writer.close()
        total = sum(recorder.counts.values())
        print(f'wrote {args.output}: {total} messages on {len(recorder.counts)} topics')
        for topic, seconds in sorted(recorder.first_seen.items(), key=lambda item: item[1]):
            name = recorder.name_in_bag(topic)
            print(f'  {name}: {recorder.counts[topic]} messages'
                  + (f' (from {topic})' if name != topic else '')
                  + f', first seen {seconds:.2f} s after the start')
        for topic, why in sorted(recorder.skipped.items()):
            print(f'  not recorded: {topic}: {why}', file=sys.stderr)
        missing = recorder.missing()
        if missing:
            print(f'uwarm-manip record: warning: never published: {", ".join(missing)}',
                  file=sys.stderr)
        return 1 if missing else 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _add_remap_arguments(parser, what):
    """play's and record's `--remap FROM:=TO ...` (as `ros2 bag play` has) and the ROS
    arguments after `--ros-args` (`main` puts them in `ros_args`; `bag.remap`)."""
    parser.add_argument('--remap', nargs='+', action='extend', default=[],
                        metavar='FROM:=TO', help=f'{what}; also as `--ros-args -r FROM:=TO`, '
                                                 f'with any other ROS argument')
    parser.set_defaults(ros_args=[])


def _bag_rcl_arguments(command, ros_args):
    """`ros_args` checked by rcl's own parser (one line for what it cannot take), as
    rclpy.init's args."""
    from ..ros.command_line import check_arguments
    from ..ros.errors import RosArgumentError
    argv = [f'uwarm-manip {command}', *ros_args]
    try:
        if ros_args and check_arguments(argv) == 'help':
            raise UsageError('--help goes before --ros-args')
    except RosArgumentError as exc:
        raise UsageError(str(exc)) from None
    return argv


DEFAULT_CLOCK_HZ = 40.0      # play --clock: rosbag2's default (bag.play.DEFAULT_CLOCK_HZ too)


def add_bag_parsers(sub):
    """replay, play, record, check (docs/bags.md)."""
    p = sub.add_parser('replay', help='evaluate every JointState of a bag offline',
                       description='Replay a bag (rosbag2 MCAP / SQLite3, ROS 1) through the '
                                   'model: MCAP with the live node\'s topics, CSV, PNG plot.')
    p.add_argument('bag', metavar='BAG', help='input bag (directory, .mcap, .db3 or ROS 1 .bag)')
    add_arm_arguments(p)
    p.add_argument('--topic', default='/joint_states', help='JointState topic (default '
                                                            '/joint_states)')
    p.add_argument('--out', metavar='OUT.mcap', help='write the node\'s messages to this MCAP file')
    p.add_argument('--csv', metavar='OUT.csv', help='write one row per sample')
    p.add_argument('--plot', metavar='OUT.png', help='plot the measures over time')
    p.add_argument('--every', type=int, default=1, metavar='N',
                   help='markers on every N-th sample only in --out (default 1)')
    add_current_argument(p)
    p.add_argument('--jobs', type=int, default=None, metavar='J',
                   help='worker processes (default: the usable cores)')
    add_vehicle_arguments(p)
    add_plan_topic_argument(p)
    p.set_defaults(func=_bag_command(cmd_replay))

    p = sub.add_parser('play', help='publish a bag\'s JointStates (and the vehicle\'s IMU and '
                       'odometry) with their recorded timing',
                       description='Publish the JointState messages of a bag, and its '
                                   'sensor_msgs/Imu and nav_msgs/Odometry topics, into the ROS '
                                   'graph with their recorded timing (scaled by --rate), in '
                                   'log-time order.')
    p.add_argument('bag', metavar='BAG', help='input bag')
    p.add_argument('--rate', type=float, default=1.0, metavar='R',
                   help='playback speed factor (default 1)')
    p.add_argument('--loop', action='store_true', help='play again and again until Ctrl-C')
    p.add_argument('--topic', default='/joint_states',
                   help='JointState topic of the bag, published under the same name')
    p.add_argument('--wait', type=float, default=2.0, metavar='S',
                   help='wait up to S seconds for a subscriber before starting (default 2)')
    p.add_argument('--subscribers', type=int, default=None, metavar='N',
                   help='start once N subscriptions matched (default: once the matched ones '
                        'stop changing; another process can take up to ~3 s to be discovered)')
    p.add_argument('--clock', type=float, nargs='?', const=DEFAULT_CLOCK_HZ, default=None,
                   metavar='HZ', help='publish the bag\'s time on /clock (rosgraph_msgs/Clock) '
                                      f'HZ times a second (default {DEFAULT_CLOCK_HZ:g}), for '
                                      'nodes with use_sim_time')
    for kind, msgtype in (('imu', 'sensor_msgs/Imu'), ('odometry', 'nav_msgs/Odometry')):
        p.add_argument(f'--{kind}-topic', default=None, metavar='TOPIC',
                       help=f'{msgtype} topic of the bag to play under its own name (default: '
                            f"every {msgtype} topic of the bag; '' = none)")
    _add_remap_arguments(p, 'publish the bag\'s topic FROM on TO (e.g. /joint_states:='
                            '/rov2/joint_states, to feed a second monitor)')
    p.set_defaults(func=_bag_command(cmd_play))

    p = sub.add_parser('record', help='record live topics into an MCAP bag',
                       description='Record topics of the live graph into a rosbag2 MCAP file '
                                   'until Ctrl-C, SIGTERM (or --duration); or finish a '
                                   'recording that was cut short (--recover).')
    p.add_argument('-o', '--output', metavar='OUT.mcap',
                   help='output MCAP file (written as the messages come; must not exist)')
    p.add_argument('--recover', metavar='FILE',
                   help='finish FILE, a recording whose process was killed (no footer): its '
                        'complete messages become a valid MCAP file in its place (left as it was '
                        'when there is nothing to recover)')
    p.add_argument('topics', nargs='*', metavar='TOPIC', help='topics to record (default: all)')
    p.add_argument('--duration', type=float, default=None, metavar='S',
                   help='stop after S seconds (default: at Ctrl-C)')
    _add_remap_arguments(p, 'record the graph\'s topic TO under the name FROM (a named '
                            'topic FROM is then subscribed as TO)')
    p.set_defaults(func=_bag_command(cmd_record))

    p = sub.add_parser('check', help='check a recorded live run against the model',
                       description='Recompute the model for every recorded output of the node '
                                   '(matched by stamp) and report the largest deviation per '
                                   'measure; exit 1 above --tol.')
    p.add_argument('bag', metavar='BAG', help='bag with the JointState input and the node output')
    add_arm_arguments(p)
    p.add_argument('--topic', default='/joint_states', help='JointState input topic')
    p.add_argument('--tol', type=float, default=1e-6, metavar='T',
                   help='largest relative deviation accepted (default 1e-6: the live node '
                        'evaluates one sample, check a batch; near singular states the two '
                        'differ by ~1e-9)')
    p.add_argument('--node', default='manipulability_monitor', help='name of the recorded node')
    p.add_argument('--namespace', default='', help='namespace of the recorded node')
    add_vehicle_arguments(p)
    p.set_defaults(func=_bag_command(cmd_check))


# ------------------------------------------------------------------ plan-check (issue 22)
def _plot_targets(path, count):
    """One PNG per plan: `path` itself for one plan, `<stem>_<k><ext>` for several."""
    if count == 1:
        return [path]
    ext = Path(path).suffix
    stem = path[:len(path) - len(ext)]
    return [f'{stem}_{k}{ext or ".png"}' for k in range(count)]


def cmd_plan_check(args):
    from ..model.plan import PlanCheck, check_plan
    from ..model.spline import PlanError
    from .plan_check import check_to_dict, format_check, plot_check, read_plan_file
    arm = load_arm_from_args(args)
    current = _current(args)
    gravity = _vector_option(args.gravity, '--gravity', 'x,y,z m/s^2')
    if not (math.isfinite(args.dt) and args.dt > 0.0):
        raise UsageError(f'--dt: must be a positive number of seconds, got {args.dt}')
    plan_path = _input_path(args.plan)
    if args.topic is None:
        try:
            plans = [(args.plan, read_plan_file(plan_path, arm), '')]
        except (DescriptionError, PlanError) as exc:
            message = str(exc)
            raise UsageError(message if message.startswith(str(plan_path))
                             else f'{args.plan}: {message}') from None
    else:
        from ..bag.errors import BagError
        from ..bag.plans import read_plans
        try:
            recorded = read_plans(plan_path, args.topic, arm)
        except BagError as exc:
            raise UsageError(str(exc)) from None
        plans = [(f'{args.topic} #{r.index} (log time {r.stamp:.3f} s)', r.plan, r.problem)
                 for r in recorded]
    targets = _plot_targets(args.plot, sum(p is not None for _, p, _ in plans)) \
        if args.plot else []
    for target in targets:
        problem = output_problem(target, inputs=[plan_path] + _arm_inputs(args))
        if problem:
            raise UsageError(f'--plot: {target}: {problem}')
    results: list[tuple[str, PlanCheck | None, str]] = []
    failed = False
    for label, plan, problem in plans:
        if plan is None:
            results.append((label, None, problem))
            failed = True
            continue
        try:
            checked = check_plan(arm, plan, current=current, gravity=gravity, dt=args.dt)
        except ValueError as exc:          # PlanError (dt), StateError (inputs the model refuses)
            raise UsageError(f'{label}: {exc}') from None
        results.append((label, checked, ''))
        failed = failed or not checked.media['water'].feasible
    if args.json:
        records = [dict(plan=label, refused=problem) if check is None else
                   dict(plan=label, **check_to_dict(check)) for label, check, problem in results]
        print(json.dumps(records[0] if args.topic is None else {'plans': records}))
    else:
        for label, check, problem in results:
            print(f'{label}: refused: {problem}' if check is None else format_check(check, label))
    if targets:
        with AtomicOutputs() as outputs:
            drawn = [(label, check) for label, check, _ in results if check is not None]
            for target, (label, check) in zip(targets, drawn):
                plot_check(check, outputs.add(target), f'{arm.name}: {label}')
        for target in targets:
            print(f'wrote {target}', file=sys.stderr if args.json else sys.stdout)
    return 1 if failed else 0


def add_plan_topic_argument(parser):
    """--plan-topic T of replay and review: the JointTrajectory plans recorded there are checked
    (docs/bags.md, "Plans")."""
    parser.add_argument('--plan-topic', metavar='T',
                        help='JointTrajectory topic whose recorded plans are checked against the '
                             'torque limits and reported beside the run')


def add_plan_check_parser(sub):
    """plan-check (docs/model.md "A planned trajectory")."""
    p = sub.add_parser('plan-check', help='check a planned joint trajectory against the torque '
                       'limits in water and in air, and the slow-down it needs',
                       description='Sample a JointTrajectory (YAML/JSON file, or every one on '
                                   '--topic of a bag) along the joint trajectory controller\'s '
                                   'spline and check its torques in water and in air. Exit 0 '
                                   'feasible in water, 1 not, 2 bad input.')
    p.add_argument('plan', metavar='PLAN', help='YAML or JSON file with the JointTrajectory '
                   'fields (joint_names, points), or a bag with --topic')
    add_arm_arguments(p)
    p.add_argument('--topic', help='JointTrajectory topic of the bag PLAN (every message on it)')
    add_current_argument(p)
    p.add_argument('--gravity', metavar='GX,GY,GZ',
                   help="gravity in the base frame, m/s^2 (default: the arm file's)")
    p.add_argument('--dt', type=float, default=0.01, metavar='S',
                   help='sampling step, s (default 0.01; every waypoint is sampled too)')
    p.add_argument('--json', action='store_true', help='print one JSON object instead of text')
    p.add_argument('--plot', metavar='OUT.png', help='torque ratios and guaranteed acceleration '
                   'over time, water and air (one file per plan of a bag: OUT_<k>.png)')
    p.set_defaults(func=cmd_plan_check)


def build_parser():
    parser = argparse.ArgumentParser(
        prog='uwarm-manip',
        description='Dynamic manipulability of underwater robot arms (water and air side by side).')
    parser.add_argument('--version', action='version', version=f'%(prog)s {package_version()}')
    sub = parser.add_subparsers(dest='command', required=True, metavar='COMMAND')

    p = sub.add_parser('evaluate', help='evaluate the model at one state and print the result',
                       description='Evaluate the underwater and in-air model at one joint state.')
    add_arm_arguments(p)
    p.add_argument('--q', required=True, metavar='Q1,Q2,...',
                   help='joint positions, rad (revolute) or m (prismatic)')
    p.add_argument('--qd', required=True, metavar='QD1,QD2,...',
                   help='joint velocities, rad/s or m/s')
    add_current_argument(p)
    vehicle = p.add_argument_group('the arm on a moving vehicle', 'base-frame coordinates '
                                   '(docs/model.md section 7); default: a still base')
    vehicle.add_argument('--gravity', metavar='GX,GY,GZ',
                         help="gravity in the base frame, m/s^2 (default: the arm file's; a "
                              "pitched or rolled vehicle turns it)")
    vehicle.add_argument('--base-twist', metavar='VX,VY,VZ,WX,WY,WZ',
                         help='velocity of the base origin (m/s) and angular velocity (rad/s) '
                              'relative to the world')
    vehicle.add_argument('--base-accel', metavar='AX,AY,AZ,ALX,ALY,ALZ',
                         help='acceleration of the base origin (m/s^2) and angular acceleration '
                              '(rad/s^2) relative to the world')
    p.add_argument('--drag', choices=('exact', 'paper'), default='exact',
                   help='drag model: exact strip integral (default) or the paper\'s closed form '
                        '(comparison only; it ignores the water current)')
    p.add_argument('--json', action='store_true', help='print one JSON object instead of a table')
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser('demo', help='run the main job on the bundled example',
                       description='Run the bundled example and write its results to OUT.')
    p.add_argument('--out', default='out', help='output folder (default: out)')
    p.add_argument('--live', action='store_true',
                   help='also play the bag through the live monitor node (DDS), record the run '
                        'and check it')
    p.add_argument('--real', action='store_true',
                   help='replay the real Reach Alpha 5 recording (bags/alpha5_hinsdale2023_'
                        'traj003-1.mcap) through its published URDF (config/urdf/'
                        'alpha5_bluerov.urdf) instead')
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser('paper', help="reproduce the paper's Section IV (Figs. 3-11)",
                       description="Sweep the paper's 2-link arm tip from [0, 0] to [2, 0] and "
                                   'write Figs. 3-11, a summary, a drag-model comparison (PNG) '
                                   'and the plotted numbers (CSV) to OUT.')
    p.add_argument('--out', default=str(Path('out', 'paper')),
                   help='output folder, created if missing (default: out/paper; `make paper` '
                        'writes docs/figures)')
    p.add_argument('--arm', default='config/arms/paper_2link.yaml',
                   help='the 2-link arm file (default: config/arms/paper_2link.yaml, thin-rod '
                        'inertia; config/arms/paper_2link_solid.yaml for solid cylinders)')
    p.set_defaults(func=cmd_paper)
    p = sub.add_parser('monitor', help='run the online monitor node (JointState in, measures, '
                       'diagnostics and ellipsoid markers out)',
                       description='Run the manipulability_monitor ROS 2 node until Ctrl-C '
                                   '(see docs/node.md). --arm overrides the params file\'s '
                                   'arm_file; --urdf FILE (URDF or .xacro) with --hydro FILE '
                                   'gives the node robot_description and hydrodynamics_file.')
    p.add_argument('--params-file', metavar='YAML',
                   help='ROS parameter file (default: the package\'s config/monitor.yaml)')
    add_arm_arguments(p)
    p.add_argument('--rate', type=float, metavar='HZ', help='tick rate, overrides rate_hz')
    p.add_argument('ros_args', nargs=argparse.REMAINDER,
                   help='further ROS arguments, from --ros-args on: --ros-args -p '
                        'marker_scale:=0.01 -r __ns:=/rov (manipulability_monitor --help lists '
                        'the parameters)')
    p.set_defaults(func=cmd_monitor)

    p = sub.add_parser('hydro-from-urdf', help='write a hydrodynamics file from the simulator '
                       'plugin blocks of a URDF / xacro description',
                       description='Translate the uuv_simulator / DAVE underwater_object_plugin '
                                   'and gz-sim Hydrodynamics blocks of a description into a '
                                   'hydrodynamics file, every value commented (docs/urdf.md).')
    p.add_argument('file', metavar='FILE', help='URDF or .xacro description')
    p.add_argument('-o', '--output', metavar='HYDRO.yaml', help='output file (default: stdout)')
    p.add_argument('--from-geometry', action='store_true',
                   help='a dry description (no simulator block): write a starter file estimated '
                        'from the collision shapes (volumes, drag and strip cylinders, the '
                        'chain, the fluid), every estimate commented to check')
    add_xacro_arguments(p)
    p.set_defaults(func=cmd_hydro_from_urdf)

    add_bag_parsers(sub)
    add_review_parser(sub)
    add_plan_check_parser(sub)
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread as Ctrl-C raises KeyboardInterrupt, so that every
    command stops the same way (partial outputs removed, worker processes ended)."""


def _on_sigterm(signum, frame):
    raise Terminated()


def package_version():
    """The installed package's version (setup.py), or that of package.xml in a source tree
    that was never installed."""
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version('uwarm_manip')
    except PackageNotFoundError:
        import xml.etree.ElementTree as ElementTree
        return ElementTree.parse(package_file('package.xml')).findtext('version')


def _split_ros_args(argv):
    """`monitor ... --ros-args ...`: what follows --ros-args goes to ROS as it is (argparse
    would take it for options of its own), after a `--` that the REMAINDER argument takes."""
    if argv[:1] != ['monitor'] or '--ros-args' not in argv:
        return argv
    k = argv.index('--ros-args')
    return argv if '--' in argv[:k] else argv[:k] + ['--'] + argv[k:]


def _split_bag_ros_args(argv):
    """`play|record ... --ros-args ...`: (the arguments before --ros-args, it and those after
    it, for rcl), so that argparse never sees ROS's own options."""
    if argv[:1] in (['play'], ['record']) and '--ros-args' in argv:
        k = argv.index('--ros-args')
        return argv[:k], argv[k:]
    return argv, None


def main(argv=None):
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    argv, bag_ros_args = _split_bag_ros_args(argv)
    args = parser.parse_args(_attach_negative_lists(_split_ros_args(argv)))
    if bag_ros_args is not None:
        args.ros_args = bag_ros_args
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if in_main_thread else None
    try:
        return args.func(args)
    except (UsageError, ModelError) as exc:
        # ModelError: a state or an arm the model refuses that a handler did not name an
        # option for (evaluate's StateErrors are UsageErrors by then); bad input all the same
        print(f'uwarm-manip {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except Terminated:
        return 128 + signal.SIGTERM
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:           # e.g. `uwarm-manip evaluate ... | head`: not an error
        return stdout_closed()
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == '__main__':
    sys.exit(main())
