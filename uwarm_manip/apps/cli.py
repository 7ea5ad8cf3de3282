"""The `uwarm-manip` command line: every sub-command's arguments and handlers are here; the
work is done by the modules they call.

The ROS node and the bag tools (rclpy, rosbags) are imported inside their handlers, on purpose:
loading them costs about half a second, which `evaluate`, `paper` and `hydro-from-urdf` do not
need to pay. Everything else is imported here.

Exit codes: 0 success, 1 a check failed (e.g. `check` above tolerance), 2 bad input.
"""
import argparse
import json
import math
import os
import re
import signal
import sys
import threading

import numpy as np

from ..description.arm_file import load_arm
from ..description.errors import DescriptionError
from ..description.hydro_from_urdf import hydro_from_urdf
from ..description.plausibility import check_dh_arm
from ..description.urdf import load_urdf_arm
from ..description.xacro_files import parse_xacro_args
from ..files.atomic import AtomicOutputs
from ..files.paths import package_file, resolve_user_path
from ..model.evaluation import evaluate
from .demo import run_demo
from .errors import UsageError
from .paper import run_paper
from .paper_sweep import NotPaperArm
from .report import evaluation_to_dict, format_table


def _floats(text, what):
    try:
        values = [float(v) for v in text.split(',') if v.strip() != '']
    except ValueError:
        raise UsageError(f'{what}: expected comma-separated numbers, got {text!r}') from None
    if not values:
        raise UsageError(f'{what}: expected comma-separated numbers, got {text!r}')
    if not all(math.isfinite(v) for v in values):
        raise UsageError(f'{what}: expected finite numbers, got {text!r}')
    return values


# A value like '-0.4,1.1' (a number list starting with a minus): argparse takes it for an
# option, so `--q -0.4,1.1` is rewritten to `--q=-0.4,1.1` before parsing.
_NEGATIVE_LIST = re.compile(r'^-(\d|\.\d)[^,]*,')


def _attach_negative_lists(argv):
    out = []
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


def _current(args):
    """--current X,Y,Z as three floats (m/s, base frame), or None when not given."""
    return _vector_option(args.current, '--current', 'x,y,z m/s')


def _input_path(path):
    """A file named on the command line: as given when it exists (relative to the working
    directory), else looked up among the package's files (e.g. config/arms/paper_2link.yaml)."""
    return path if path is None or os.path.exists(path) else resolve_user_path(path)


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
    result = evaluate(arm, np.array(q), np.array(qd), current=_current(args),
                      gravity=_vector_option(args.gravity, '--gravity', 'x,y,z m/s^2'),
                      base_twist=_vector_option(args.base_twist, '--base-twist',
                                                'vx,vy,vz m/s,wx,wy,wz rad/s'),
                      base_accel=_vector_option(args.base_accel, '--base-accel',
                                                'ax,ay,az m/s^2,alx,aly,alz rad/s^2'),
                      drag=args.drag)
    if args.json:
        print(json.dumps(evaluation_to_dict(result)))
    else:
        print(format_table(result, arm.name))
    return 0


def cmd_demo(args):
    if args.live and args.real:
        raise UsageError('give --live or --real, not both')
    try:
        return run_demo(args.out, live=args.live, real=args.real,
                        warn=warning_printer(args.command))
    except DescriptionError as exc:
        raise UsageError(str(exc)) from None


def cmd_paper(args):
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise UsageError(f'--out: {args.out} exists and is not a directory')
    arm = _load_arm(args)
    try:
        run_paper(args.out, arm)
    except NotPaperArm as exc:
        raise UsageError(f'--arm {args.arm}: {exc}') from None
    except OSError as exc:
        raise UsageError(f'--out {args.out}: {exc.strerror or exc}') from None
    return 0


def cmd_monitor(args):
    from ..ros.node import main as node_main
    ros_args = ['--ros-args', '--params-file',
                resolve_user_path(args.params_file or package_file('config/monitor.yaml'))]
    if args.arm is not None:
        ros_args += ['-p', f'arm_file:={args.arm}']
    if args.rate is not None:
        ros_args += ['-p', f'rate_hz:={args.rate}']
    extra = args.ros_args[1:] if args.ros_args[:1] == ['--'] else args.ros_args
    return node_main(['uwarm-manip-monitor'] + ros_args + extra)


def cmd_hydro_from_urdf(args):
    xacro_args, package_paths = xacro_options(args)
    command = ' '.join(['uwarm-manip hydro-from-urdf', args.file]
                       + [f'--xacro-arg {a}' for a in args.xacro_arg]
                       + [f'--package-path {p}' for p in args.package_path])
    try:
        text = hydro_from_urdf(_input_path(args.file), warn=warning_printer(args.command),
                               xacro_args=xacro_args, package_paths=package_paths,
                               command=command)
    except DescriptionError as exc:
        raise UsageError(str(exc)) from None
    if args.output is None:
        sys.stdout.write(text)
        return 0
    try:
        with AtomicOutputs() as outputs, open(outputs.add(args.output), 'w') as stream:
            stream.write(text)
    except OSError as exc:
        raise UsageError(f'-o {args.output}: {exc.strerror or exc}') from None
    print(f'wrote {args.output}: review its "implausible" and "not represented" notes',
          file=sys.stderr)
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


def cmd_replay(args):
    from ..bag.replay import replay
    if not (args.out or args.csv or args.plot):
        print('uwarm-manip replay: no --out, --csv or --plot given: evaluating only',
              file=sys.stderr)
    summary = replay(args.bag, args.arm_model, topic=args.topic, out=args.out, csv=args.csv,
                     plot=args.plot, every=args.every, current=args.current, jobs=args.jobs)
    print(f'replayed {summary.samples} samples of {args.bag} in {summary.seconds:.2f} s '
          f'({summary.rate:,.0f} samples/s)' + (f', {summary.rejected} rejected'
                                                  if summary.rejected else ''))
    for path in summary.outputs:
        print(f'wrote {path}')
    return 0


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
    report = check(args.bag, arm, topic=args.topic, config=config)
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
                        report_plots=args.report_plots)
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
    p.set_defaults(func=_bag_command(cmd_review))


def _spin_in_thread(node):
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    return executor, thread


def cmd_play(args):
    import rclpy

    from ..bag.play import BagPlayer
    rclpy.init()
    node = rclpy.create_node('uwarm_bag_play')
    try:
        player = BagPlayer(node, args.bag, topic=args.topic, rate=args.rate, loop=args.loop)
        player.wait_for_subscribers(args.wait)      # publishing needs no spinning
        count = player.run()
        print(f'published {count} JointState messages on {player.publisher.topic_name}')
        return 0
    except KeyboardInterrupt:
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def cmd_record(args):
    import rclpy

    from ..bag.output import McapBagWriter, check_mcap_target
    from ..bag.record import Recorder
    check_mcap_target(args.output, '-o')
    stop = threading.Event()
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    node = rclpy.create_node('uwarm_bag_record')
    try:
        with AtomicOutputs() as outputs:
            writer = McapBagWriter(outputs.scratch(args.output))
            recorder = Recorder(node, writer, args.topics)
            executor, thread = _spin_in_thread(node)
            print(f'recording {", ".join(args.topics) or "all topics"} to {args.output} '
                  f'(Ctrl-C to stop)', file=sys.stderr)
            stop.wait(args.duration)
            recorder.stop()
            executor.shutdown()
            thread.join(timeout=2.0)
            writer.close(outputs.add(args.output))
        total = sum(recorder.counts.values())
        print(f'wrote {args.output}: {total} messages on {len(recorder.counts)} topics')
        for topic, why in sorted(recorder.skipped.items()):
            print(f'  not recorded: {topic}: {why}', file=sys.stderr)
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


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
    p.set_defaults(func=_bag_command(cmd_replay))

    p = sub.add_parser('play', help='publish a bag\'s JointStates with their recorded timing',
                       description='Publish the JointState messages of a bag into the ROS graph '
                                   'with their recorded timing (scaled by --rate).')
    p.add_argument('bag', metavar='BAG', help='input bag')
    p.add_argument('--rate', type=float, default=1.0, metavar='R',
                   help='playback speed factor (default 1)')
    p.add_argument('--loop', action='store_true', help='play again and again until Ctrl-C')
    p.add_argument('--topic', default='/joint_states',
                   help='JointState topic of the bag, published under the same name')
    p.add_argument('--wait', type=float, default=2.0, metavar='S',
                   help='wait up to S seconds for a subscriber before starting (default 2)')
    p.set_defaults(func=_bag_command(cmd_play))

    p = sub.add_parser('record', help='record live topics into an MCAP bag',
                       description='Record topics of the live graph into a rosbag2 MCAP file '
                                   'until Ctrl-C (or --duration).')
    p.add_argument('-o', '--output', required=True, metavar='OUT.mcap', help='output MCAP file')
    p.add_argument('topics', nargs='*', metavar='TOPIC', help='topics to record (default: all)')
    p.add_argument('--duration', type=float, default=None, metavar='S',
                   help='stop after S seconds (default: at Ctrl-C)')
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
    p.set_defaults(func=_bag_command(cmd_check))


def build_parser():
    parser = argparse.ArgumentParser(
        prog='uwarm-manip',
        description='Dynamic manipulability of underwater robot arms (water and air side by side).')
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
                        'traj003.mcap) through its published URDF (config/urdf/'
                        'alpha5_bluerov.urdf) instead')
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser('paper', help="reproduce the paper's Section IV (Figs. 3-11)",
                       description="Sweep the paper's 2-link arm tip from [0, 0] to [2, 0] and "
                                   'write Figs. 3-11, a summary, a drag-model comparison (PNG) '
                                   'and the plotted numbers (CSV) to OUT.')
    p.add_argument('--out', required=True, help='output folder (created if missing)')
    p.add_argument('--arm', default='config/arms/paper_2link.yaml',
                   help='the 2-link arm file (default: config/arms/paper_2link.yaml, thin-rod '
                        'inertia; config/arms/paper_2link_solid.yaml for solid cylinders)')
    p.set_defaults(func=cmd_paper)
    p = sub.add_parser('monitor', help='run the online monitor node (JointState in, measures, '
                       'diagnostics and ellipsoid markers out)',
                       description='Run the manipulability_monitor ROS 2 node until Ctrl-C '
                                   '(see docs/node.md).')
    p.add_argument('--params-file', metavar='YAML',
                   help='ROS parameter file (default: the package\'s config/monitor.yaml)')
    p.add_argument('--arm', help='arm file, overrides the parameter file\'s arm_file')
    p.add_argument('--rate', type=float, metavar='HZ', help='tick rate, overrides rate_hz')
    p.add_argument('ros_args', nargs=argparse.REMAINDER,
                   help='further ROS arguments, e.g. -- --ros-args -p marker_scale:=0.01')
    p.set_defaults(func=cmd_monitor)

    p = sub.add_parser('hydro-from-urdf', help='write a hydrodynamics file from the simulator '
                       'plugin blocks of a URDF / xacro description',
                       description='Translate the uuv_simulator / DAVE underwater_object_plugin '
                                   'and gz-sim Hydrodynamics blocks of a description into a '
                                   'hydrodynamics file, every value commented (docs/urdf.md).')
    p.add_argument('file', metavar='FILE', help='URDF or .xacro description')
    p.add_argument('-o', '--output', metavar='HYDRO.yaml', help='output file (default: stdout)')
    add_xacro_arguments(p)
    p.set_defaults(func=cmd_hydro_from_urdf)

    add_bag_parsers(sub)
    add_review_parser(sub)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(_attach_negative_lists(sys.argv[1:] if argv is None else argv))
    try:
        return args.func(args)
    except UsageError as exc:
        print(f'uwarm-manip {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:           # e.g. `uwarm-manip evaluate ... | head`: not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == '__main__':
    sys.exit(main())
