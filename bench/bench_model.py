"""Benchmark of the core model: single-sample evaluation and batch throughput, with Pinocchio's
rigid-body-only crba + nonLinearEffects + frame Jacobian on the same chain as the yardstick.

Run: `make bench` (installs the bench-only requirements) or `.venv/bin/python bench/bench_model.py`.
Targets (2-core machine): 6-joint single evaluation < 0.5 ms median; batch < 15 us per sample at
N = 1000. Prints figures only; nothing here is a pass/fail test.
"""
import argparse
import os
import statistics
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from uwarm_manip import evaluate, load_arm  # noqa: E402
from uwarm_manip.allocator import keep_freed_memory  # noqa: E402

ARMS = ('config/arms/paper_2link.yaml', 'config/arms/rov_arm_6dof.yaml')


def per_call_times(func, calls):
    """Wall time of each of `calls` calls (s), after a warm-up."""
    for _ in range(20):
        func()
    times = []
    for _ in range(calls):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return np.array(times)


def batch_time_per_sample(arm, n_samples, repeats, rng):
    q = rng.uniform(-np.pi, np.pi, (n_samples, arm.dof))
    qd = rng.uniform(-1.0, 1.0, (n_samples, arm.dof))
    evaluate(arm, q, qd)
    best = min(_timed(lambda: evaluate(arm, q, qd)) for _ in range(repeats))
    return best / n_samples


def _timed(func):
    start = time.perf_counter()
    func()
    return time.perf_counter() - start


def pinocchio_chain(arm):
    """The same kinematic chain and rigid-body inertias as a Pinocchio model (bench only)."""
    import pinocchio as pin
    model = arm.model
    pmodel = pin.Model()
    pmodel.gravity.linear = np.array(arm.gravity)
    parent = 0
    for i, joint in enumerate(arm.joints):
        axis = model.axis[i]
        if model.revolute[i]:
            jmodel = pin.JointModelRevoluteUnaligned(axis)
        else:
            jmodel = pin.JointModelPrismaticUnaligned(axis)
        placement = pin.SE3(model.placement[i, :3, :3].copy(), model.placement[i, :3, 3].copy())
        parent = pmodel.addJoint(parent, jmodel, placement, joint.name)
        post = joint.joint_to_link
        link = joint.link
        com = post[:3, :3] @ link.com + post[:3, 3]
        inertia = post[:3, :3] @ link.inertia @ post[:3, :3].T
        pmodel.appendBodyToJoint(parent, pin.Inertia(link.mass, com, inertia), pin.SE3.Identity())
    tool_placement = pin.SE3(np.eye(3), model.tool.copy())
    frame = pmodel.addFrame(pin.Frame('tool', parent, 0, tool_placement, pin.FrameType.OP_FRAME))
    return pin, pmodel, pmodel.createData(), frame


def pinocchio_figures(arm, calls, rng):
    """Median time of crba + nonLinearEffects + frame Jacobian, and the largest relative
    difference between Pinocchio's M, C qd + G and J and the library's air values."""
    try:
        pin, pmodel, pdata, frame = pinocchio_chain(arm)
    except ImportError:
        return None
    q = rng.uniform(-np.pi, np.pi, arm.dof)
    qd = rng.uniform(-1.0, 1.0, arm.dof)

    def yardstick():
        pin.crba(pmodel, pdata, q)
        pin.nonLinearEffects(pmodel, pdata, q, qd)
        pin.computeFrameJacobian(pmodel, pdata, q, frame, pin.LOCAL_WORLD_ALIGNED)

    times = per_call_times(yardstick, calls)
    mass = pin.crba(pmodel, pdata, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    nle = pin.nonLinearEffects(pmodel, pdata, q, qd)
    jac = pin.computeFrameJacobian(pmodel, pdata, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
    air = evaluate(arm, q, qd).media['air']
    ours_jac = evaluate(arm, q, qd).J
    rows = arm.model.task_rows

    def rel(a, b):
        return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))
    agreement = max(rel(air.M, mass), rel(air.C + air.G, nle), rel(ours_jac, jac[rows]))
    return float(np.median(times)), agreement


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--calls', type=int, default=3000, help='single-sample calls per arm')
    parser.add_argument('--batch', type=int, default=1000, help='batch size N')
    parser.add_argument('--repeats', type=int, default=20, help='batch repeats (best is kept)')
    parser.add_argument('--rounds', type=int, default=3,
                        help='single-sample rounds (the one with the lowest median is kept)')
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    arms = [load_arm(os.path.join(ROOT, path)) for path in ARMS]
    # Batches with glibc's default allocator first (the setting cannot be undone), then with
    # the freed-memory reuse that the CLI, node and replay workers switch on at start-up.
    default_batch = [batch_time_per_sample(arm, args.batch, args.repeats, rng) for arm in arms]
    tuned = keep_freed_memory()
    print(f'uwarm_manip model benchmark  (numpy {np.__version__}, {os.cpu_count()} cores, '
          f'allocator reuse {"on" if tuned else "unavailable"})')
    print(f'{"arm":14s} {"single median":>14s} {"p90":>9s} {"batch/sample":>13s} '
          f'{"(default alloc)":>15s} {"pinocchio":>10s} {"ratio":>6s} {"agree":>8s}')
    for arm, default in zip(arms, default_batch):
        q = rng.uniform(-np.pi, np.pi, arm.dof)
        qd = rng.uniform(-1.0, 1.0, arm.dof)
        # The machine is a shared VM: keep the round with the lowest median of `rounds`.
        single = min((per_call_times(lambda: evaluate(arm, q, qd), args.calls)
                      for _ in range(args.rounds)), key=np.median)
        batch = batch_time_per_sample(arm, args.batch, args.repeats, rng)
        yard = pinocchio_figures(arm, args.calls, rng)
        median = statistics.median(single)
        yard_text = ('not installed', '', '') if yard is None else (
            f'{yard[0] * 1e6:8.1f}us', f'{median / yard[0]:6.0f}', f'{yard[1]:8.1e}')
        print(f'{arm.name:14s} {median * 1e3:11.3f} ms {np.percentile(single, 90) * 1e3:6.3f} ms '
              f'{batch * 1e6:10.2f} us {default * 1e6:12.2f} us {yard_text[0]:>10s} '
              f'{yard_text[1]:>6s} {yard_text[2]:>8s}')
    print(f'single: water + air, all ellipsoids, one state (median of {args.calls} calls, best of '
          f'{args.rounds} rounds); batch: N = {args.batch} states in one call (best of '
          f'{args.repeats}), with freed-memory reuse and with the default allocator;')
    print('pinocchio: rigid-body crba + nonLinearEffects + frame Jacobian (air only, no '
          'hydrodynamics, no ellipsoids); ratio = single / pinocchio; agree = largest relative '
          'difference of M, C qd + G and J between the two (air).')


if __name__ == '__main__':
    main()
