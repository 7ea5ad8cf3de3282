"""Soak of the monitor node: JointStates at --input-hz (1 kHz) into the node ticking at --rate-hz
(1 kHz) for --duration s (30 minutes), the node's resident memory (RSS) sampled over time.

The node runs as its own process (`python -m uwarm_manip.ros.node` of this tree, as
bench_node.py starts it; config/monitor.yaml, a private DDS domain), fed by `bench_node`'s
feeder process (a smooth 6-joint motion with velocities); this process subscribes to the
kinematic measure (counts what the node publishes)
and to the markers (so that they are built, as with RViz open). Printed: RSS at 1, 5, 10, 20,
30 ... minutes, the least-squares slope of RSS over the last half of the run (MB per hour:
near zero when the curve has flattened), the measures received per second, and the node's own
statistics line at the end. --csv writes every RSS sample (elapsed s, RSS bytes).
"""
import argparse
import os
import subprocess
import sys
import time

from bench_node import NODE, ROOT, end_run, node_env, node_unavailable, spin_probe, start_feeder

MARKS_MIN = (1, 5, 10, 20, 30, 45, 60, 90, 120)


def soak(duration, rate_hz, input_hz, sample_s, extra_args=()):
    """[(elapsed s, RSS bytes)] of the node, measures received, the node's statistics line."""
    import psutil
    import rclpy
    from std_msgs.msg import Float64
    from visualization_msgs.msg import MarkerArray

    from uwarm_manip.description.arm_file import load_arm
    from uwarm_manip.files.paths import package_file

    arm = load_arm(package_file('config/arms/rov_arm_6dof.yaml'))
    env = node_env(201, 230)
    os.environ.update(env)
    node = subprocess.Popen([*NODE, '--ros-args', '--params-file', 'config/monitor.yaml',
                             '-p', f'rate_hz:={float(rate_hz)}', *extra_args],
                            cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = rclpy.create_node('soak_probe', context=context)
    received = [0]
    probe.create_subscription(Float64, '/manipulability_monitor/kinematic/measure',
                              lambda _: received.__setitem__(0, received[0] + 1), 100)
    probe.create_subscription(MarkerArray, '/manipulability_monitor/ellipsoids',
                              lambda _: None, 10)
    executor, spinner = spin_probe(probe, context)
    feeder, ready, stop = start_feeder(arm.joint_names, input_hz)
    samples = []
    try:
        deadline = time.monotonic() + 30.0
        while not ready.wait(0.05):
            if time.monotonic() > deadline or node.poll() is not None or not feeder.is_alive():
                raise RuntimeError('the monitor node or the feeder did not come up')
        process = psutil.Process(node.pid)
        start = time.monotonic()
        received[0] = 0
        while True:
            elapsed = time.monotonic() - start
            samples.append((elapsed, process.memory_info().rss))
            if elapsed >= duration or node.poll() is not None:
                break
            time.sleep(min(sample_s, max(0.0, duration - elapsed)))
        count = received[0]
    finally:
        stop.set()
        feeder.join(timeout=30)
        stderr = end_run(node, executor, spinner, probe, context)
    summary = [line for line in stderr.splitlines() if 'ticks ' in line]
    return samples, count, summary[-1] if summary else stderr.strip()[-500:]


def rss_at(samples, seconds):
    """The RSS sample nearest to `seconds` (bytes), or None past the end."""
    if seconds > samples[-1][0] + 1.0:
        return None
    return min(samples, key=lambda s: abs(s[0] - seconds))[1]


def slope_mb_per_hour(samples):
    """Least-squares slope of RSS over the last half of the run, MB/h."""
    import numpy as np
    half = samples[-1][0] / 2.0
    t, rss = np.array([s for s in samples if s[0] >= half]).T
    return float(np.polyfit(t / 3600.0, rss / 1e6, 1)[0])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=1800.0, help='seconds (1800)')
    parser.add_argument('--rate-hz', type=float, default=1000.0, help='node rate_hz (1000)')
    parser.add_argument('--input-hz', type=float, default=1000.0, help='JointState rate (1000)')
    parser.add_argument('--sample-s', type=float, default=5.0, help='RSS sampling period (5)')
    parser.add_argument('--csv', help='write every (elapsed s, RSS bytes) sample here')
    args = parser.parse_args(argv)
    problem = node_unavailable('bench_soak')
    if problem:
        print(problem, file=sys.stderr)
        return 2
    print(f'soak: node at {args.rate_hz:g} Hz, {args.input_hz:g} Hz JointState input, '
          f'{args.duration:g} s, {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}',
          flush=True)
    samples, count, summary = soak(args.duration, args.rate_hz, args.input_hz, args.sample_s)
    if args.csv:
        with open(args.csv, 'w') as stream:
            stream.write('elapsed_s,rss_bytes\n')
            stream.writelines(f'{t:.1f},{rss}\n' for t, rss in samples)
    print(f'RSS at start {samples[0][1] / 1e6:.2f} MB')
    for minute in MARKS_MIN:
        rss = rss_at(samples, minute * 60.0)
        if rss is not None:
            print(f'RSS at {minute:3d} min {rss / 1e6:.2f} MB')
    print(f'RSS slope over the last half: {slope_mb_per_hour(samples):+.3f} MB/h')
    print(f'measures received: {count} ({count / samples[-1][0]:.1f}/s)')
    print(f'node: {summary}')
    print(f'load average {os.getloadavg()[0]:.2f} at end')
    return 0


if __name__ == '__main__':
    sys.exit(main())
