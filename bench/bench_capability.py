"""Benchmark of the acceleration capability (the zonotope of docs/model.md 4.5, issue 11) for the
6-joint arm, with pycapacity's `robot.acceleration_polytope` (vertex enumeration by hyperplane
shifting) for the same J, M, bias and torque limits as the yardstick, in the same run.

Run: `make bench` (installs the bench-only requirements) or `.venv/bin/python
bench/bench_capability.py [--batch 1000] [--repeats 20] [--polytopes 200] [--callgrind 100]`.

What it measures:
- our side: one batch `evaluate` of N random states with threads=1, per sample (best of the
  repeats): the whole evaluation, water and air, ellipsoids and capability;
- the capability's share of it: the compiled core cannot be asked to skip the capability, so
  `valgrind --tool=callgrind` counts the instructions of `uwarm::capability` (both media) and of
  `uwarm::evaluate` on a small batch; share x per-sample time estimates its cost (skipped with a
  message when valgrind is missing);
- pycapacity: the median time of one `acceleration_polytope` call for the rigid (air) M and bias
  of the same states, and whether its vertex set equals ours (the hull vertices of the 2^n
  torque-box corners, test/oracles.py) shifted by Jdot qd, which pycapacity leaves out; and the
  guaranteed acceleration from its half-spaces against ours.
- the same for a six-row task (x, y, z, rx, ry, rz; issue 21) with n = 6 (rov_arm_6dof_pose.yaml)
  and n = 7 (a random 7-joint arm): whole evaluation per sample and the capability's share.
Target (issue 11): the capability <= 2 us per sample for n = 6. Prints figures; no pass/fail.
"""
import argparse
import glob
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, 'test'))

import oracles  # noqa: E402

from uwarm_manip import evaluate, load_arm  # noqa: E402

ARM = os.path.join(ROOT, 'config', 'arms', 'rov_arm_6dof.yaml')
POSE_ARM = os.path.join(ROOT, 'config', 'arms', 'rov_arm_6dof_pose.yaml')
SIX = ('x', 'y', 'z', 'rx', 'ry', 'rz')
# The child run under callgrind: one batch of `n` random states of `arm` (an arm file, or
# 'random7': the 7-joint random arm of six_row_arms), one thread.
CALLGRIND_CHILD = """
import sys
import numpy as np
sys.path.insert(0, {root!r})
sys.path.insert(0, {bench!r})
from bench_capability import arm_named
from uwarm_manip import evaluate
arm = arm_named({arm!r})
rng = np.random.default_rng(1)
q, qd = rng.uniform(-np.pi, np.pi, ({n}, arm.dof)), rng.uniform(-1.0, 1.0, ({n}, arm.dof))
evaluate(arm, q, qd, threads=1)
"""


def arm_named(name):
    """An arm file, or 'random7': a 7-joint spatial arm (test/oracles.py's random arm, all
    revolute, seed 7) with the six-row task."""
    import dataclasses
    if name != 'random7':
        return load_arm(name)
    rng = np.random.default_rng(7)
    arm = oracles.random_arm(rng, n=7, types=['revolute'] * 7)
    return dataclasses.replace(arm, task_space=SIX)


def random_states(arm, count, rng):
    return rng.uniform(-np.pi, np.pi, (count, arm.dof)), rng.uniform(-1.0, 1.0, (count, arm.dof))


def batch_seconds_per_sample(arm, q, qd, repeats):
    """Best wall time of `repeats` single-thread batch evaluations, per sample (s)."""
    evaluate(arm, q, qd, threads=1)
    best = float('inf')
    for _ in range(repeats):
        start = time.perf_counter()
        evaluate(arm, q, qd, threads=1)
        best = min(best, time.perf_counter() - start)
    return best / len(q)


def callgrind_share(samples, arm=ARM):
    """Instructions of uwarm::capability / uwarm::evaluate on a `samples` batch of `arm`
    (arm_named), or a sentence saying why not. The ROS wheels re-execute the interpreter, hence
    --trace-children."""
    if shutil.which('valgrind') is None or shutil.which('callgrind_annotate') is None:
        return None, 'valgrind (callgrind) not installed: capability share not measured'
    with tempfile.TemporaryDirectory() as folder:
        script = os.path.join(folder, 'child.py')
        with open(script, 'w', encoding='utf-8') as handle:
            handle.write(CALLGRIND_CHILD.format(root=ROOT, bench=os.path.dirname(__file__),
                                                arm=arm, n=samples))
        subprocess.run(['valgrind', '--tool=callgrind', '--trace-children=yes',
                        f'--callgrind-out-file={folder}/callgrind.%p', sys.executable, script],
                       check=True, capture_output=True)
        counts = {'capability': 0, 'evaluate': 0}
        for path in glob.glob(os.path.join(folder, 'callgrind.*')):
            report = subprocess.run(['callgrind_annotate', '--inclusive=yes', '--threshold=100',
                                     path], check=True, capture_output=True, text=True).stdout
            for name in counts:
                for match in re.finditer(r'^\s*([\d,]+) .*uwarm::' + name + r'\(', report,
                                         re.MULTILINE):
                    counts[name] += int(match.group(1).replace(',', ''))
    if not counts['evaluate']:
        return None, 'callgrind found no uwarm::evaluate (stripped core?): share not measured'
    return counts, None


def pycapacity_figures(arm, result, count):
    """Median seconds per acceleration_polytope call (air M and bias of the first `count`
    states), how many vertex sets equal ours, the largest vertex distance (m/s^2) and the
    largest difference of the guaranteed acceleration from its half-spaces (m/s^2)."""
    from pycapacity.robot import acceleration_polytope
    tau_max = np.array([j.effort_limit for j in arm.joints])
    air = result.media['air']
    times, equal, distance, guaranteed = [], 0, 0.0, 0.0
    for k in range(count):
        jac, mass, bias, jdot_qd = result.J[k], air.M[k], air.bias[k], result.Jdot_qd[k]
        start = time.perf_counter()
        polytope = acceleration_polytope(jac, mass, tau_max, -tau_max, bias)
        times.append(time.perf_counter() - start)
        theirs = polytope.vertices.T + jdot_qd
        _, corners = oracles.torque_box_corners(jac, mass, bias, jdot_qd, tau_max)
        ours = corners[oracles.corner_hull(corners)[3]]
        gaps = np.linalg.norm(theirs[:, None, :] - ours[None, :, :], axis=2)
        worst = max(gaps.min(axis=1).max(), gaps.min(axis=0).max())
        scale = np.abs(corners).max()
        equal += int(worst <= 1e-9 * scale)
        distance = max(distance, worst)
        # Their half-spaces H (x - Jdot qd) <= d: support along the unit normals.
        normals = np.asarray(polytope.H)
        offsets = (np.asarray(polytope.d).ravel() + normals @ jdot_qd) / np.linalg.norm(normals,
                                                                                     axis=1)
        guaranteed = max(guaranteed, abs(offsets.min()
                                         - air.capability.guaranteed_acceleration[k]))
    return statistics.median(times), equal, distance, guaranteed


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--batch', type=int, default=1000, help='states in the timed batch')
    parser.add_argument('--repeats', type=int, default=20, help='timed batch calls (best kept)')
    parser.add_argument('--polytopes', type=int, default=200, help='pycapacity calls')
    parser.add_argument('--callgrind', type=int, default=100,
                        help='batch size counted under callgrind (0: skip)')
    parser.add_argument('--no-pycapacity', action='store_true',
                        help='skip the pycapacity yardstick (when it is not installed)')
    args = parser.parse_args()
    arm = load_arm(ARM)
    rng = np.random.default_rng(0)
    q, qd = random_states(arm, args.batch, rng)
    per_sample = batch_seconds_per_sample(arm, q, qd, args.repeats)
    print(f'arm {arm.name} (n = {arm.dof}, m = {len(arm.task_space)}), batch {args.batch}, '
          f'threads=1')
    print(f'  evaluate, whole sample (water + air, ellipsoids, capability): '
          f'{per_sample * 1e6:.2f} us/sample (best of {args.repeats})')
    counts, why = (callgrind_share(args.callgrind) if args.callgrind
                   else (None, 'callgrind skipped (--callgrind 0)'))
    capability = None
    if counts:
        share = counts['capability'] / counts['evaluate']
        capability = share * per_sample
        print(f'  callgrind, {args.callgrind} samples: uwarm::evaluate '
              f'{counts["evaluate"] / args.callgrind:,.0f} Ir/sample, uwarm::capability '
              f'{counts["capability"] / args.callgrind:,.0f} Ir/sample (both media): share '
              f'{share:.3f}')
        print(f'  capability, estimated: {capability * 1e6:.2f} us/sample (share x time; '
              f'target <= 2 us)')
    else:
        print(f'  {why}')
    if args.no_pycapacity:
        six_row_costs(args, rng)
        return
    result = evaluate(arm, q[:args.polytopes], qd[:args.polytopes], threads=1)
    median, equal, distance, guaranteed = pycapacity_figures(arm, result, args.polytopes)
    print(f'pycapacity acceleration_polytope (air), {args.polytopes} states: '
          f'{median * 1e3:.3f} ms/polytope (median)')
    print(f'  vertex sets equal to ours (hull of the 2^n corners + Jdot qd): '
          f'{equal}/{args.polytopes}, largest vertex distance {distance:.2e} m/s^2; '
          f'guaranteed acceleration from its half-spaces within {guaranteed:.2e} m/s^2')
    print(f'ratio pycapacity / our whole evaluation: {median / per_sample:,.0f}')
    if capability:
        print(f'ratio pycapacity / our capability: {median / capability:,.0f}')
    six_row_costs(args, rng)


def six_row_costs(args, rng):
    """The capability of a six-row task (x, y, z, rx, ry, rz: facets from the 5-subsets of the
    generators) for n = 6 (the pose arm) and n = 7, against the same evaluation's whole cost and
    the 3-row arm's capability."""
    print('six-row task (x, y, z, rx, ry, rz):')
    for label, name in (('n = 6, rov_arm_6dof_pose', POSE_ARM), ('n = 7, random arm', 'random7')):
        arm = arm_named(name)
        q, qd = random_states(arm, args.batch, rng)
        per_sample = batch_seconds_per_sample(arm, q, qd, args.repeats)
        line = f'  {label}: evaluate {per_sample * 1e6:.2f} us/sample'
        counts, why = (callgrind_share(args.callgrind, name) if args.callgrind
                       else (None, 'callgrind skipped'))
        if counts:
            share = counts['capability'] / counts['evaluate']
            line += (f'; callgrind: uwarm::evaluate {counts["evaluate"] / args.callgrind:,.0f} '
                     f'Ir/sample, uwarm::capability {counts["capability"] / args.callgrind:,.0f}'
                     f' Ir/sample (both media), share {share:.3f}, capability estimated '
                     f'{share * per_sample * 1e6:.2f} us/sample')
        else:
            line += f' ({why})'
        print(line)


if __name__ == '__main__':
    main()
