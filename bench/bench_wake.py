"""What idling costs the next evaluation, and how often a busy thread is stalled anyway.

1. One `evaluate` of the 6-joint arm right after the thread slept, against right after it spun
   (polled the clock with sched_yield) for as long, and back to back. The monitor's `tick_wait`
   choice rests on this figure (docs/node.md): on a virtual machine a CPU that goes idle comes
   back slow (the hypervisor ran something else on it meanwhile, caches are cold).
2. Stalls of a thread that spins on the last CPU (gaps between two clock reads), with the other
   CPUs idle and with a process keeping CPU 0 busy: the machine's noise floor under a latency
   target, since nothing a tick does can be faster than its CPU being there.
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
    from uwarm_manip.model.evaluation import evaluate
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


def stalls(cpu, seconds, busy_cpu=None):
    """Gaps (s) longer than 50 us between consecutive clock reads of a loop spinning on `cpu`
    for `seconds`, optionally while a child process spins on `busy_cpu`."""
    import subprocess
    hog = None
    if busy_cpu is not None:
        hog = subprocess.Popen([sys.executable, '-c', 'while True: pass'],
                               preexec_fn=lambda: os.sched_setaffinity(0, {busy_cpu}))
        time.sleep(0.3)
    saved = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {cpu})
    try:
        gaps = []
        last = time.perf_counter()
        end = last + seconds
        while last < end:
            now = time.perf_counter()
            if now - last > 50e-6:
                gaps.append(now - last)
            last = now
    finally:
        os.sched_setaffinity(0, saved)
        if hog is not None:
            hog.kill()
            hog.wait()
    return np.array(gaps)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--calls', type=int, default=2000, help='evaluations per case (2000)')
    parser.add_argument('--gaps-ms', default='0.5,1,2', help='idle gaps, ms (0.5,1,2)')
    parser.add_argument('--stall-seconds', type=float, default=10.0,
                        help='spinning time per stall case, s (10; 0 = skip)')
    args = parser.parse_args(argv)
    from uwarm_manip.description.arm_file import load_arm
    from uwarm_manip.files.paths import package_file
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
    cpus = sorted(os.sched_getaffinity(0))
    if args.stall_seconds > 0 and len(cpus) > 1:
        print(f'stalls of a loop spinning on CPU {cpus[-1]}, {args.stall_seconds:g} s per case')
        print(f'{"other CPUs":>24s} {">0.2 ms":>8s} {">0.5 ms":>8s} {">1 ms":>8s} {"max ms":>8s}')
        for label, busy in (('idle', None), (f'CPU {cpus[0]} busy', cpus[0])):
            gaps = stalls(cpus[-1], args.stall_seconds, busy) * 1e3
            print(f'{label:>24s} {(gaps > 0.2).sum():8d} {(gaps > 0.5).sum():8d} '
                  f'{(gaps > 1.0).sum():8d} {gaps.max(initial=0.0):8.2f}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
