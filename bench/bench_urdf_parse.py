"""What reading a description costs: the URDF reader on long chains, and the xacro expansion.

1. `parse_urdf` of a chain of N fixed joints (N = 250 ... 2000, the most `limits.URDF_ELEMENTS`
   accepts), with the reader's linear loop check, and the quadratic check it replaced (walk every
   link up to the root, issue 25 item 6) timed on the same parsed tree in the same run: the
   ratio shows the growth.
2. Reach's Alpha 5 description (test/data/reach) expanded by the package (restricted evaluator
   in a child process with a budget) against upstream xacro in this process, unrestricted: the
   price of not running the file's code.
"""
import argparse
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
REACH = os.path.join(ROOT, 'test', 'data', 'reach')
ALPHA5 = os.path.join(REACH, 'reach_description', 'description', 'alpha_5', 'standard_jaws',
                      'alpha_5.config.xacro')


def chain(joints):
    links = ''.join(f'<link name="l{i}"/>' for i in range(joints + 1))
    body = ''.join(f'<joint name="j{i}" type="fixed"><parent link="l{i}"/>'
                   f'<child link="l{i + 1}"/></joint>' for i in range(joints))
    return f'<robot name="chain">{links}{body}</robot>'


def quadratic_loop_check(robot):
    """The loop check as it was: every link walked up to the root (O(n^2) on a chain)."""
    for name in robot.links:
        seen, link = set(), name
        while link in robot.parent_joint:
            if link in seen:
                raise ValueError('loop')
            seen.add(link)
            link = robot.joints[robot.parent_joint[link]].parent


def best(call, rounds):
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rounds', type=int, default=3)
    args = parser.parse_args()
    from uwarm_manip.description.urdf_reader import parse_urdf
    print('| joints | parse_urdf (linear check) | per joint | old quadratic check alone | '
          'ratio old check / whole parse |')
    print('|---|---|---|---|---|')
    for joints in (250, 500, 1000, 1999):
        text = chain(joints)
        parse = best(lambda: parse_urdf(text), args.rounds)
        robot = parse_urdf(text)
        old = best(lambda: quadratic_loop_check(robot), args.rounds)
        print(f'| {joints} | {parse * 1e3:.1f} ms | {parse / joints * 1e6:.1f} µs | '
              f'{old * 1e3:.1f} ms | {old / parse:.2f} |')
    from uwarm_manip.description.xacro_files import expand_xacro
    ours = best(lambda: expand_xacro(ALPHA5, package_paths=[REACH]), args.rounds)
    import xacro

    from uwarm_manip.description.xacro_files import _ament_prefix

    def upstream():
        with _ament_prefix([REACH]):
            xacro.process_file(ALPHA5).toxml()
    theirs = best(upstream, args.rounds)
    print(f'\nReach Alpha 5 xacro: the package {ours:.2f} s (child process, restricted), upstream '
          f'xacro in-process {theirs:.3f} s: ratio {ours / theirs:.0f}')


if __name__ == '__main__':
    main()
