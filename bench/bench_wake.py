"""What idling costs the next evaluation: one `evaluate` of the 6-joint arm right after the
thread slept, against right after it spun (polled the clock with sched_yield) for as long, and
back to back. The monitor's `tick_wait` choice rests on this figure (docs/node.md).

On a virtual machine a CPU that goes idle comes back slow (the hypervisor ran something else on
it meanwhile, caches are cold); a thread that never sleeps keeps it warm.
"""
import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def _spin(seconds):
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        os.sched_yield()


def timed_evaluations(arm, gap_s, idle, calls):
    """Durations (s) of `calls` evaluations, each after `gap_s` of idle ('sleep' | 'spin')."""
    from uwarm_manip.evaluation import evaluate
    rng = np.random.default_rng(0)
    q, qd = rng.uniform(-1.0, 1.0, (64, arm.dof)), rng.uniform(-1.0, 1.0, (64, arm.dof))
    durations = np.empty(calls)
    for k in range(calls):
        if gap_s > 0.0:
            time.sleep(gap_s) if idle == 'sleep' else _spin(gap_s)
        started = time.perf_counter()
        evaluate(arm, q[k % 64], qd[k % 64])
        durations[k] = time.perf_counter() - started
    return durations


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--calls', type=int, default=2000, help='evaluations per case (2000)')
    parser.add_argument('--gaps-ms', default='0.5,1,2', help='idle gaps, ms (0.5,1,2)')
    args = parser.parse_args(argv)
    from uwarm_manip.allocator import keep_freed_memory
    from uwarm_manip.arm_file import load_arm
    from uwarm_manip.paths import package_file
    keep_freed_memory()
    arm = load_arm(package_file('config/arms/rov_arm_6dof.yaml'))
    print(f'evaluate, 6-joint arm, {args.calls} calls per case, load average '
          f'{os.getloadavg()[0]:.2f}')
    print(f'{"before each call":>24s} {"p50 ms":>8s} {"p90 ms":>8s} {"p99 ms":>8s}')
    cases = [(0.0, 'spin')] + [(float(g) * 1e-3, idle) for g in args.gaps_ms.split(',')
                               for idle in ('sleep', 'spin')]
    for gap, idle in cases:
        label = 'nothing' if gap == 0.0 else f'{idle} {gap * 1e3:g} ms'
        p50, p90, p99 = np.percentile(timed_evaluations(arm, gap, idle, args.calls),
                                      [50, 90, 99]) * 1e3
        print(f'{label:>24s} {p50:8.3f} {p90:8.3f} {p99:8.3f}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
