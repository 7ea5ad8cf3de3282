"""The `uwarm-manip` command line: every sub-command's arguments are defined here; the work is
done by the modules they call (imported lazily, so `evaluate` does not load ROS).

Exit codes: 0 success, 1 a check failed (e.g. `check` above tolerance), 2 bad input.
"""
import argparse
import json
import sys


class UsageError(Exception):
    """Bad command-line input: printed as one line, exit code 2."""


def _floats(text, what):
    try:
        values = [float(v) for v in text.split(',') if v.strip() != '']
    except ValueError:
        raise UsageError(f'{what}: expected comma-separated numbers, got {text!r}') from None
    if not values:
        raise UsageError(f'{what}: expected comma-separated numbers, got {text!r}')
    return values


def _load_arm(args):
    from .arm_file import ArmFileError, load_arm
    try:
        return load_arm(args.arm)
    except ArmFileError as exc:
        raise UsageError(str(exc)) from None


def cmd_evaluate(args):
    import numpy as np

    from .evaluation import evaluate
    from .report import evaluation_to_dict, format_table
    arm = _load_arm(args)
    q, qd = _floats(args.q, '--q'), _floats(args.qd, '--qd')
    for name, values in (('--q', q), ('--qd', qd)):
        if len(values) != arm.dof:
            raise UsageError(f'{name}: arm {arm.name} has {arm.dof} joints '
                             f'({", ".join(arm.joint_names)}), got {len(values)} values')
    current = None
    if args.current is not None:
        current = _floats(args.current, '--current')
        if len(current) != 3:
            raise UsageError(f'--current: expected 3 values (x, y, z m/s), got {len(current)}')
    result = evaluate(arm, np.array(q), np.array(qd), current=current, drag=args.drag)
    if args.json:
        print(json.dumps(evaluation_to_dict(result)))
    else:
        print(format_table(result, arm.name))
    return 0


def cmd_demo(args):
    from .demo import run_demo
    return run_demo(args.out)


def cmd_paper(args):
    import os

    from .paper import run_paper
    from .paper_sweep import NotPaperArm
    from .paths import resolve_user_path
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise UsageError(f'--out: {args.out} exists and is not a directory')
    args.arm = resolve_user_path(args.arm)
    arm = _load_arm(args)
    try:
        run_paper(args.out, arm)
    except NotPaperArm as exc:
        raise UsageError(f'--arm {args.arm}: {exc}') from None
    except OSError as exc:
        raise UsageError(f'--out {args.out}: {exc.strerror or exc}') from None
    return 0


def build_parser():
    parser = argparse.ArgumentParser(
        prog='uwarm-manip',
        description='Dynamic manipulability of underwater robot arms (water and air side by side).')
    sub = parser.add_subparsers(dest='command', required=True, metavar='COMMAND')

    p = sub.add_parser('evaluate', help='evaluate the model at one state and print the result',
                       description='Evaluate the underwater and in-air model at one joint state.')
    p.add_argument('--arm', required=True, help='arm file (YAML, see README "Arm files")')
    p.add_argument('--q', required=True, metavar='Q1,Q2,...',
                   help='joint positions, rad (revolute) or m (prismatic)')
    p.add_argument('--qd', required=True, metavar='QD1,QD2,...',
                   help='joint velocities, rad/s or m/s')
    p.add_argument('--current', metavar='X,Y,Z',
                   help='water velocity in the base frame, m/s (default: the arm file\'s)')
    p.add_argument('--drag', choices=('exact', 'paper'), default='exact',
                   help='drag model: exact strip integral (default) or the paper\'s closed form '
                        '(comparison only)')
    p.add_argument('--json', action='store_true', help='print one JSON object instead of a table')
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser('demo', help='run the main job on the bundled example',
                       description='Run the bundled example and write its results to OUT.')
    p.add_argument('--out', default='out', help='output folder (default: out)')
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
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except UsageError as exc:
        print(f'uwarm-manip {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
