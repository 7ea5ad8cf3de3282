"""Benchmark of the plan check (issue 22): `check_plan` on a 1,000-sample plan of the 6-joint
arm, water and air, slow-down included, on one thread.

Run: `.venv/bin/python bench/bench_plan.py [--samples 1000] [--rounds 7] [--current 0.5,0.2,0]`.

What it measures, in the same run (the VM's speed drifts and its 2 cores are shared, so the
figure to compare is the ratio to the yardstick):
- `check`: one `check_plan` call (the spline, one full `evaluate` for the measures, the
  inverse-dynamics trials of both media's slow-down searches), best of the rounds;
- yardstick: one batch `evaluate` of the same 1,000 states with threads=1 (water and air, the
  ellipsoids and the capability), best of the rounds;
- `inverse dynamics`: one call of the core's inverse-dynamics batch on the same states;
- wall-clock and CPU time of this thread (the CPU time leaves out the waits for a core);
- the work of the search: the number of trial calls and of sample evaluations they made.
Target (issue 22): <= 50 ms per check on one core. Prints figures; no pass/fail.
"""
import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from uwarm_manip import evaluate, load_arm  # noqa: E402
from uwarm_manip.model import plan as plan_module  # noqa: E402
from uwarm_manip.model.spline import make_plan  # noqa: E402


def _best(func, rounds):
    """(wall s, this thread's CPU s): the best of `rounds` calls each. The CPU time leaves out
    the time the thread waited for a core while other jobs held both."""
    wall, cpu = [], []
    for _ in range(rounds):
        start, start_cpu = time.perf_counter(), time.thread_time()
        func()
        wall.append(time.perf_counter() - start)
        cpu.append(time.thread_time() - start_cpu)
    return min(wall), min(cpu)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--samples', type=int, default=1000)
    parser.add_argument('--rounds', type=int, default=7)
    parser.add_argument('--current', default='0.5,0.2,0', help='water current X,Y,Z m/s')
    args = parser.parse_args()
    arm = load_arm(os.path.join(ROOT, 'config', 'arms', 'rov_arm_6dof.yaml'))
    rng = np.random.default_rng(0)
    points = 9
    duration = 4.0
    times = np.linspace(0.0, duration, points)
    positions = rng.uniform(-1.0, 1.0, (points, arm.dof))
    velocities = rng.uniform(-0.5, 0.5, (points, arm.dof))
    velocities[0] = velocities[-1] = 0.0
    plan = make_plan(times, positions, velocities, np.zeros((points, arm.dof)))
    dt = duration / (args.samples - 1)
    current = np.array([float(x) for x in args.current.split(',')])

    calls = []
    original = plan_module.joint_torques

    def counted(*a, **k):
        calls.append(len(a[1]))
        return original(*a, **k)

    result = plan_module.check_plan(arm, plan, dt=dt, current=current)
    samples = result.samples
    plan_module.joint_torques = counted
    plan_module.check_plan(arm, plan, dt=dt, current=current)
    plan_module.joint_torques = original
    check = _best(lambda: plan_module.check_plan(arm, plan, dt=dt, current=current),
                  args.rounds)
    full = _best(lambda: evaluate(arm, samples.q, samples.qd, current=current, threads=1),
                 args.rounds)
    inverse = _best(lambda: original(arm, samples.q, samples.qd, samples.qdd, current=current),
                    args.rounds)
    n = len(samples.time)
    print(f'arm {arm.name} ({arm.dof} joints), {n} samples, current {args.current} m/s, '
          f'load average {os.getloadavg()[0]:.2f}')
    for medium, part in result.media.items():
        print(f'  {medium}: feasible {part.feasible}, worst {part.worst.ratio:.3f} '
              f'({part.worst.joint} at {part.worst.time:.3f} s), slowdown {part.slowdown}')
    for label, (wall, cpu) in (('check_plan', check), ('evaluate (yardstick)', full),
                               ('inverse dynamics', inverse)):
        print(f'{label:22s} wall {wall * 1e3:7.2f} ms ({wall / full[0]:5.2f} x yardstick)   '
              f'CPU {cpu * 1e3:7.2f} ms ({cpu / full[1]:5.2f} x yardstick)')
    print(f'search: {len(calls)} inverse-dynamics calls, {sum(calls)} sample evaluations '
          f'({sum(calls) / n:.1f} x the plan)')


if __name__ == '__main__':
    main()
