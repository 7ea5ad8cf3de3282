"""Benchmark of the compiled core: single-sample evaluation from Python, batches on one and on
all cores, the cost of the vehicle terms, with Pinocchio's rigid-body-only crba +
nonLinearEffects + frame Jacobian on the same chain as the yardstick, in the same run.

Run: `make bench` (installs the bench-only requirements) or `.venv/bin/python bench/bench_model.py`.
Targets (issue 10, 6-joint arm, water + air, three ellipsoids each and the capability): single
evaluate <= 25 us median and <= 10x Pinocchio; batch N = 1000 one thread <= 2.5 us/sample
(<= 1x Pinocchio per call); N = 100,000 on all cores reported with the 1 -> 2 thread scaling.
Issue 15: the vehicle terms (base twist, acceleration, current) cost <= 10 % of the per-sample
time. Prints figures only; nothing here is a pass/fail test.
"""
import argparse
import os
import statistics
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from uwarm_manip import compiled_model, evaluate, load_arm  # noqa: E402
from uwarm_manip.model.evaluation import ELLIPSOIDS, MEDIA  # noqa: E402

ARMS = ('config/arms/paper_2link.yaml', 'config/arms/rov_arm_6dof.yaml')


def per_call_times(func, calls):
    """Wall time of each of `calls` calls (s), after a warm-up."""
    for _ in range(200):
        func()
    times = np.empty(calls)
    for k in range(calls):
        start = time.perf_counter()
        func()
        times[k] = time.perf_counter() - start
    return times


def best_median(func, calls, rounds):
    """The lowest median of `rounds` rounds (the VM's speed drifts)."""
    return min(statistics.median(per_call_times(func, calls)) for _ in range(rounds))


def batch_seconds_per_sample(arm, q, qd, repeats, threads, **vehicle):
    evaluate(arm, q, qd, threads=threads, **vehicle)
    best = min(_timed(lambda: evaluate(arm, q, qd, threads=threads, **vehicle))
               for _ in range(repeats))
    return best / len(q)


def _timed(func):
    start = time.perf_counter()
    func()
    return time.perf_counter() - start


def read_everything(evaluation):
    """Touch every field of a single-sample record (what a front end reading all would pay)."""
    for name in ('q', 'qd', 'current', 'ee_position', 'J', 'Jdot_qd', 'kinematic_measure'):
        getattr(evaluation, name)
    for medium in MEDIA:
        result = evaluation.media[medium]
        for term in ('M', 'C', 'D', 'G', 'F', 'bias'):
            getattr(result, term)
        for kind in ELLIPSOIDS:
            e = result.ellipsoid(kind)
            for name in ('measure', 'semi_axes', 'axes', 'center', 'saturated', 'torque_margin'):
                getattr(e, name)
        for name in ('guaranteed_acceleration', 'volume', 'max_deceleration', 'generators'):
            getattr(result.capability, name)


def pinocchio_chain(arm):
    """The same kinematic chain and rigid-body inertias as a Pinocchio model (bench only)."""
    import pinocchio as pin
    model = compiled_model(arm)
    pmodel = pin.Model()
    pmodel.gravity.linear = np.array(arm.gravity)
    parent = 0
    for i, joint in enumerate(arm.joints):
        axis = model.axis[i]
        jmodel = (pin.JointModelRevoluteUnaligned(axis) if model.revolute[i]
                  else pin.JointModelPrismaticUnaligned(axis))
        placement = pin.SE3(model.placement[i, :3, :3].copy(), model.placement[i, :3, 3].copy())
        parent = pmodel.addJoint(parent, jmodel, placement, joint.name)
        post, link = joint.joint_to_link, joint.link
        com = post[:3, :3] @ link.com + post[:3, 3]
        inertia = post[:3, :3] @ link.inertia @ post[:3, :3].T
        pmodel.appendBodyToJoint(parent, pin.Inertia(link.mass, com, inertia), pin.SE3.Identity())
    tool_placement = pin.SE3(np.eye(3), model.tool.copy())
    frame = pmodel.addFrame(pin.Frame('tool', parent, 0, tool_placement, pin.FrameType.OP_FRAME))
    return pin, pmodel, pmodel.createData(), frame


def pinocchio_figures(arm, calls, rounds, rng):
    """Median time of crba + nonLinearEffects + frame Jacobian (one call each), and the largest
    relative difference between Pinocchio's M, C qd + G and J and the library's air values."""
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

    median = best_median(yardstick, calls, rounds)
    mass = pin.crba(pmodel, pdata, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    nle = pin.nonLinearEffects(pmodel, pdata, q, qd)
    jac = pin.computeFrameJacobian(pmodel, pdata, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
    ours = evaluate(arm, q, qd, current=np.zeros(3))
    air, rows = ours.media['air'], compiled_model(arm).task_rows

    def rel(a, b):
        return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))
    agreement = max(rel(air.M, mass), rel(air.C + air.G, nle), rel(ours.J, jac[rows]))
    return median, agreement


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--calls', type=int, default=20000, help='single-sample calls per round')
    parser.add_argument('--rounds', type=int, default=3, help='rounds (lowest median kept)')
    parser.add_argument('--batch', type=int, default=1000, help='batch size N')
    parser.add_argument('--large', type=int, default=100_000, help='large batch size')
    parser.add_argument('--repeats', type=int, default=20, help='batch repeats (best is kept)')
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    cores = len(os.sched_getaffinity(0))
    print(f'uwarm_manip compiled core benchmark  ({cores} cores, load average '
          f'{os.getloadavg()[0]:.2f}, numpy {np.__version__})')
    print(f'{"arm":13s} {"single":>9s} {"+read all":>10s} {"pinocchio":>10s} {"ratio":>6s} '
          f'{"batch/sample":>13s} {"ratio":>6s} {"agree":>8s}')
    for path in ARMS:
        arm = load_arm(os.path.join(ROOT, path))
        q = rng.uniform(-np.pi, np.pi, arm.dof)
        qd = rng.uniform(-1.0, 1.0, arm.dof)
        single = best_median(lambda: evaluate(arm, q, qd), args.calls, args.rounds)
        full = best_median(lambda: read_everything(evaluate(arm, q, qd)), args.calls // 4,
                           args.rounds)
        batch_q = rng.uniform(-np.pi, np.pi, (args.batch, arm.dof))
        batch_qd = rng.uniform(-1.0, 1.0, (args.batch, arm.dof))
        batch = batch_seconds_per_sample(arm, batch_q, batch_qd, args.repeats, 1)
        yard = pinocchio_figures(arm, args.calls, args.rounds, rng)
        if yard is None:
            yard_text = f'{"not installed":>10s} {"":6s}'
            batch_ratio, agree = '', ''
        else:
            yard_text = f'{yard[0] * 1e6:8.2f}us {single / yard[0]:6.1f}'
            batch_ratio, agree = f'{batch / yard[0]:6.2f}', f'{yard[1]:8.1e}'
        print(f'{arm.name:13s} {single * 1e6:7.2f}us {full * 1e6:8.2f}us {yard_text} '
              f'{batch * 1e6:11.2f}us {batch_ratio:>6s} {agree:>8s}', flush=True)
    print('single: one evaluate (water + air, three ellipsoids and the capability each) from '
          'Python, the lazy record built; +read all: and every field read; median of '
          f'{args.calls} calls, best of {args.rounds} rounds. batch: N = {args.batch} in one '
          f'call, one thread (best of {args.repeats}). pinocchio: rigid-body crba + '
          'nonLinearEffects + frame Jacobian from Python (air only, no hydrodynamics, no '
          'ellipsoids); ratio = ours / pinocchio; agree = largest relative difference of M, '
          'C qd + G and J (air).')

    arm = load_arm(os.path.join(ROOT, ARMS[1]))
    q = rng.uniform(-np.pi, np.pi, (args.large, arm.dof))
    qd = rng.uniform(-1.0, 1.0, (args.large, arm.dof))
    print(f'\nlarge batch, {arm.name}, N = {args.large:,} (best of 3):')
    one = None
    for threads in sorted({1, 2, cores}):
        seconds = batch_seconds_per_sample(arm, q, qd, 3, threads)
        one = one or seconds
        print(f'  {threads} thread(s): {seconds * 1e6:6.2f} us/sample, '
              f'{1 / seconds:12,.0f} samples/s, speed-up {one / seconds:4.2f}', flush=True)

    # The vehicle terms: the same states with a moving base in a current, against a still base
    # in still water (single samples and a batch, same run).
    vehicle = dict(base_twist=[0.3, -0.1, 0.05, 0.02, 0.05, -0.1],
                   base_accel=[0.2, 0.1, -0.3, 0.01, -0.02, 0.05], current=[0.2, 0.1, 0.0],
                   gravity=[0.3, -0.2, -9.8])
    still = dict(current=[0.0, 0.0, 0.0])
    q1, qd1 = q[0], qd[0]
    single_still = best_median(lambda: evaluate(arm, q1, qd1, **still), args.calls, args.rounds)
    single_moving = best_median(lambda: evaluate(arm, q1, qd1, **vehicle), args.calls,
                                args.rounds)
    batch_still = batch_seconds_per_sample(arm, q[:args.batch], qd[:args.batch], args.repeats, 1,
                                           **still)
    batch_moving = batch_seconds_per_sample(arm, q[:args.batch], qd[:args.batch], args.repeats,
                                            1, **vehicle)
    print(f'\nvehicle terms, {arm.name}: single {single_still * 1e6:.2f} -> '
          f'{single_moving * 1e6:.2f} us ({100 * (single_moving / single_still - 1):+.1f} %), '
          f'batch {batch_still * 1e6:.2f} -> {batch_moving * 1e6:.2f} us/sample '
          f'({100 * (batch_moving / batch_still - 1):+.1f} %)')


if __name__ == '__main__':
    main()
