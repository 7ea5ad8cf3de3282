#!/usr/bin/env python3
"""The monitor's messages of one state: the compiled message layer (`ros.encoding`, the ROS
message packages' generated Fast CDR serializers) against the Python builder (`ros.messages` +
rclpy's serialize_message), in the same run (issue 20 benchmark).

For the 6-joint arm (both media, three ellipsoids and the capability mesh each: 16 markers,
~360 points) and the planar 2-link arm, times per message kind: the MarkerArray, the
DiagnosticArray (with a MonitorStatus of a node that uses the vehicle inputs), the Float64
measures, and one whole tick's messages (`build_messages`). Each figure is the median of
`--calls` calls, the lowest of `--rounds` rounds. Target: MarkerArray build <= 50 us.

Usage: python bench/bench_messages.py [--calls 2000] [--rounds 3]
"""
import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from builtin_interfaces.msg import Time  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402

from uwarm_manip.description.arm_file import load_arm  # noqa: E402
from uwarm_manip.model.evaluation import evaluate  # noqa: E402
from uwarm_manip.ros import encoding, messages  # noqa: E402
from uwarm_manip.ros.topics import OutputConfig  # noqa: E402

ARMS = ('rov_arm_6dof', 'paper_2link')
STAMP = Time(sec=1_700_000_000, nanosec=123_456_789)
STATUS = messages.MonitorStatus(received=123_456, rejected={'non_finite': 3},
                                vehicle_inputs=('imu', 'odometry'))


def median_us(function, calls, rounds):
    """The lowest over `rounds` of the median time of `calls` calls, us."""
    best = float('inf')
    for _ in range(rounds):
        times = []
        for _ in range(calls):
            start = time.perf_counter()
            function()
            times.append(time.perf_counter() - start)
        best = min(best, statistics.median(times))
    return best * 1e6


def python(builder):
    """A builder of ros.messages serialized as rclpy does it."""
    def run():
        out = builder()
        for _, msg in out if isinstance(out, list) else [out]:
            serialize_message(msg)
    return run


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--calls', type=int, default=2000)
    parser.add_argument('--rounds', type=int, default=3)
    args = parser.parse_args(argv)
    print(f'machine: {os.cpu_count()} cores, load average '
          f'{", ".join(f"{v:.2f}" for v in os.getloadavg())}')
    print(f'{"arm":14} {"message":12} {"python us":>10} {"compiled us":>12} {"ratio":>7}')
    for name in ARMS:
        arm = load_arm(str(ROOT / 'config' / 'arms' / f'{name}.yaml'))
        rng = np.random.default_rng(1)
        ev = evaluate(arm, rng.uniform(-1, 1, arm.dof), rng.uniform(-0.5, 0.5, arm.dof))
        config = OutputConfig.for_arm(arm)
        level, text = messages.diagnostic_level(ev, config)
        cases = {
            'markers': (lambda: messages.marker_message(ev, STAMP, config),
                        lambda: encoding.marker_message(ev, STAMP, config)),
            'diagnostics': (lambda: messages.diagnostics_message(ev, STAMP, config, STATUS,
                                                                 level, text),
                            lambda: encoding.diagnostics_message(ev, STAMP, config, STATUS,
                                                                 level, text)),
            'measures': (lambda: messages.measure_messages(ev, config),
                         lambda: encoding.measure_messages(ev, config)),
            'whole tick': (lambda: messages.build_messages(ev, STAMP, config, STATUS),
                           lambda: encoding.build_messages(ev, STAMP, config, STATUS)),
        }
        for kind, (slow, fast) in cases.items():
            calls = max(args.calls // 20, 20)
            before = median_us(python(slow), calls, args.rounds)
            after = median_us(fast, args.calls, args.rounds)
            print(f'{name:14} {kind:12} {before:10.1f} {after:12.1f} {before / after:7.1f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
