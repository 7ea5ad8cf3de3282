"""Benchmark of the online monitor node: 1 kHz JointState of the 6-joint arm in, node at 100 and
500 Hz, each for --duration s (default 30), with tick_wait sleep and spin.

The node runs as its own process (`python -m uwarm_manip.ros.node` with the running interpreter
and this tree's package first on PYTHONPATH, so a worktree or a fresh clone benchmarks its own
code; config/monitor.yaml, a private DDS domain); a feeder process publishes the JointStates (as
a controller would) and this process listens to the kinematic measure, /diagnostics and the
markers (as RViz would). By default the feeder and this process run on CPU 0 and the node's
tick thread on CPU 1 (its `cpu_affinity`): the node's hot path has a core to itself. Figures:
  published/s       kinematic measures received per second over the window (one per evaluated
                    tick); markers/s the MarkerArrays received (marker_rate_hz, 30 Hz)
  node in / out/s   JointStates the node accepted and ticks it published, per second of the
                    feeder's run (warm-up included; from the node's statistics line): what the
                    feeder delivered and what the node made of it, whatever the listener saw
  dropped           ticks the node skipped because it was more than a period late (whole run)
  short             rate x window - measures received (ticks that published nothing here)
  lat               JointState receipt (rmw receive time) -> publication of the tick's
                    measures, measured inside the node, p50 / p99 / max over the whole run
  end               the same to the end of the tick (after the diagnostics and markers when due)
  busy              the node's time per tick taking the queued JointStates and evaluating +
                    publishing, p50 / p99 (the part of the latency that is computation)
  e2e               JointState stamp (feeder wall clock at publication) -> /diagnostics arrival
                    here (diagnostics go out at diagnostics_rate_hz, 10 Hz): node latency plus
                    two DDS hops and this process's scheduling
  CPU               node process user + system time / window, % of one core (psutil); the
                    feeder's and this listener's likewise
  policy            the tick thread's scheduling policy, as the node's diagnostics report it
                    (tick_policy)
`--hog` starts one CPU-bound process (unpinned: the kernel places it) for the whole run, as an
ROV computer runs more than this node; `--realtime-priority 0,80` runs each case with the tick
thread under SCHED_OTHER and under SCHED_FIFO 80 (the `realtime_priority` parameter);
`--feeder-priority 70` runs the feeder under SCHED_FIFO 70, as a controller's loop would. The last
lines are a compact summary table of every case. Run it on a quiet machine for figures to
quote; under load they are upper bounds.
"""
import argparse
import multiprocessing
import os
import random
import re
import signal
import subprocess
import sys
import threading
import time

LOAD_CPU, NODE_CPU = 0, 1        # --pin: feeder + listener, and the node's tick thread
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NODE = [sys.executable, '-m', 'uwarm_manip.ros.node']     # this interpreter, this tree
SUMMARY = re.compile(r'ticks (\d+), published (\d+), received (\d+), rejected (\d+), '
                     r'dropped ticks (\d+)'
                     r'(?:, latency ms p50 ([\d.]+) p99 ([\d.]+) max ([\d.]+))?'
                     r'(?:, tick end latency ms p50 ([\d.]+) p99 ([\d.]+) max ([\d.]+))?'
                     r'(?:, tick busy ms p50 ([\d.]+) p99 ([\d.]+))?')


def _feeder(names, rate_hz, ready, stop, priority=0):
    """Feeder process: publish JointState at rate_hz (a smooth motion with velocities) from
    when the monitor subscribes (then `ready` is set) until `stop` is set. A process of its own,
    as a controller would be, so that the listener's callbacks do not shift its timing. It keeps
    a fixed schedule, as a controller's loop does: a late message is sent at once (up to one
    period late), so a late wake-up does not lower the rate. `priority` > 0: under SCHED_FIFO
    at that priority, as a controller's real-time loop runs."""
    if priority:
        _fifo(priority)()
    import numpy as np
    import rclpy
    from sensor_msgs.msg import JointState
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bench_feeder', context=context)
    publisher = node.create_publisher(JointState, '/joint_states', 10)
    while publisher.get_subscription_count() == 0 and not stop.is_set():
        time.sleep(0.05)
    ready.set()
    amplitude = np.array([0.6, 0.4, 0.5, 0.8, 0.6, 1.0])
    omega = np.array([0.5, 0.7, 0.9, 1.1, 1.3, 1.5])
    period = 1.0 / rate_hz
    next_time = time.perf_counter()
    msg = JointState(name=list(names))
    while not stop.is_set():
        now_wall = time.time()
        t = time.perf_counter()
        msg.position = (amplitude * np.sin(omega * t)).tolist()
        msg.velocity = (amplitude * omega * np.cos(omega * t)).tolist()
        msg.header.stamp.sec = int(now_wall)
        msg.header.stamp.nanosec = int((now_wall - int(now_wall)) * 1e9)
        publisher.publish(msg)
        next_time += period
        delay = next_time - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        elif delay < -period:                      # more than a period behind: do not burst
            next_time = time.perf_counter()
    node.destroy_node()
    rclpy.shutdown(context=context)


def node_env(low=101, high=200):
    """os.environ with a random private ROS domain (low..high), discovery on this host only,
    and this tree first on PYTHONPATH: the node started with NODE runs this tree's package."""
    return dict(os.environ, ROS_DOMAIN_ID=str(random.SystemRandom().randint(low, high)),
                ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                PYTHONPATH=os.pathsep.join([ROOT, *filter(None, [os.environ.get('PYTHONPATH')])]))


def node_unavailable(prog):
    """None when this interpreter can import the node, else the line saying what to do."""
    try:
        import uwarm_manip.ros.node  # noqa: F401  (the package, its compiled parts and rclpy)
    except ImportError as exc:
        return (f'{prog}: {sys.executable} cannot import the node ({exc}): run it with the '
                f"project's environment, e.g. .venv/bin/python bench/{prog}.py")
    return None


def _hog(stop):
    """A CPU-bound process: spin in Python until `stop` is set."""
    while not stop.is_set():
        for _ in range(100_000):
            pass


def fifo_priority(text):
    """argparse type: a SCHED_FIFO priority, 0 (normal scheduling) or 1-99."""
    value = int(text)
    if not 0 <= value <= 99:
        raise argparse.ArgumentTypeError(f'{value} is not a priority 0-99')
    return value


def _fifo(priority):
    """A function that puts the calling process (and the threads it starts afterwards) under
    SCHED_FIFO `priority`, as `chrt -f` would: a preexec_fn, or the feeder's first step."""
    return lambda: os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))


def start_hog():
    """(process, stop): one `_hog` process (spawned), started."""
    spawn = multiprocessing.get_context('spawn')
    stop = spawn.Event()
    hog = spawn.Process(target=_hog, args=(stop,), daemon=True)
    hog.start()
    return hog, stop


def start_feeder(names, input_hz, priority=0):
    """(process, ready, stop): a `_feeder` process of its own (spawned), started."""
    spawn = multiprocessing.get_context('spawn')
    ready, stop = spawn.Event(), spawn.Event()
    feeder = spawn.Process(target=_feeder, args=(names, input_hz, ready, stop, priority),
                           daemon=True)
    feeder.start()
    return feeder, ready, stop


def spin_probe(probe, context):
    """(executor, thread) spinning the listener node `probe` in a thread."""
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    return executor, spinner


def end_run(node, executor, spinner, probe, context, timeout=60):
    """SIGINT the node process (it prints its statistics line), end the listener; returns the
    node's stderr."""
    import rclpy
    node.send_signal(signal.SIGINT)
    _, stderr = node.communicate(timeout=timeout)
    executor.shutdown()
    spinner.join(timeout=5)
    probe.destroy_node()
    rclpy.shutdown(context=context)
    return stderr


def run_case(rate_hz, input_hz, duration, warmup=3.0, extra_args=(), pin=False,
             feeder_priority=0, node_priority=0):
    import numpy as np
    import psutil
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from std_msgs.msg import Float64
    from visualization_msgs.msg import MarkerArray

    from uwarm_manip.description.arm_file import load_arm
    from uwarm_manip.files.paths import package_file

    arm = load_arm(package_file('config/arms/rov_arm_6dof.yaml'))
    env = node_env()
    os.environ.update(env)
    if pin:                            # feeder and listener on one CPU, the tick on another
        extra_args = [*extra_args, '-p', f'cpu_affinity:={NODE_CPU}']
    node = subprocess.Popen([*NODE, '--ros-args', '--params-file', 'config/monitor.yaml',
                             '-p', f'rate_hz:={float(rate_hz)}', *extra_args],
                            cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_fifo(node_priority) if node_priority else None)
    all_cpus = os.sched_getaffinity(0)
    if pin:                            # this process and the feeder it starts
        os.sched_setaffinity(0, {LOAD_CPU})
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = rclpy.create_node('bench_probe', context=context)
    arrivals = []                      # (arrival wall time, stamp seconds) of diagnostics
    measures = []                      # arrival times of the kinematic measure (one per tick)
    recording = threading.Event()

    policies = set()                   # the tick thread's policy, as the diagnostics say

    def on_diagnostics(msg):
        policies.update(kv.value for kv in msg.status[0].values if kv.key == 'tick_policy')
        if recording.is_set() and msg.status[0].level != DiagnosticStatus.STALE:
            stamp = msg.header.stamp
            arrivals.append((time.time(), stamp.sec + stamp.nanosec * 1e-9))

    probe.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 100)
    marker_arrays = []                 # arrival times of the MarkerArray (subscribed, as RViz)
    probe.create_subscription(MarkerArray, '/manipulability_monitor/ellipsoids',
                              lambda _: recording.is_set() and marker_arrays.append(1), 10)
    probe.create_subscription(Float64, '/manipulability_monitor/kinematic/measure',
                              lambda _: recording.is_set() and measures.append(time.time()), 100)
    executor, spinner = spin_probe(probe, context)
    feeder, ready, stop = start_feeder(arm.joint_names, input_hz, feeder_priority)
    fed_from = None                    # when the feeder started publishing (monotonic, s)
    try:
        deadline = time.monotonic() + 30.0
        while not ready.wait(0.05):
            if time.monotonic() > deadline or node.poll() is not None or not feeder.is_alive():
                raise RuntimeError('the monitor node or the feeder did not come up')
        fed_from = time.monotonic()
        time.sleep(warmup)
        processes = [psutil.Process(pid) for pid in (node.pid, feeder.pid, os.getpid())]
        cpu0, t0 = [p.cpu_times() for p in processes], time.monotonic()
        recording.set()
        time.sleep(duration)
        recording.clear()
        cpu1, t1 = [p.cpu_times() for p in processes], time.monotonic()
    finally:
        fed_for = time.monotonic() - fed_from if fed_from is not None else float('nan')
        stop.set()
        feeder.join(timeout=30)
        os.sched_setaffinity(0, all_cpus)
        stderr = end_run(node, executor, spinner, probe, context, timeout=30)
    window = t1 - t0
    cpu, feeder_cpu, listener_cpu = [
        ((b.user - a.user) + (b.system - a.system)) / window * 100.0 for a, b in zip(cpu0, cpu1)]
    e2e = np.array([arrival - stamp for arrival, stamp in arrivals]) * 1e3
    match = SUMMARY.search(stderr)
    if match is None:
        raise RuntimeError(f'no statistics line from the node; its stderr:\n{stderr}')
    result = {'rate_hz': rate_hz, 'input_hz': input_hz, 'window_s': window,
              'published_hz': len(measures) / window,
              'markers_hz': len(marker_arrays) / window,
              'unpublished_ticks': max(0, int(round(rate_hz * window)) - len(measures)),
              'dropped_ticks': int(match.group(5)), 'cpu_percent': cpu,
              'feeder_cpu_percent': feeder_cpu, 'listener_cpu_percent': listener_cpu,
              'node_rejected': int(match.group(4)),
              'node_received_hz': int(match.group(3)) / fed_for,
              'node_published_hz': int(match.group(2)) / fed_for,
              'policy': ','.join(sorted(policies)) or '-'}
    if match.group(6):
        result.update(node_p50_ms=float(match.group(6)), node_p99_ms=float(match.group(7)),
                      node_max_ms=float(match.group(8)))
    if match.group(9):
        result.update(end_p50_ms=float(match.group(9)), end_p99_ms=float(match.group(10)))
    if match.group(12):
        result.update(busy_p50_ms=float(match.group(12)), busy_p99_ms=float(match.group(13)))
    if e2e.size:
        result.update(e2e_p50_ms=float(np.percentile(e2e, 50)),
                      e2e_p99_ms=float(np.percentile(e2e, 99)))
    return result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=30.0, help='seconds per rate (30)')
    parser.add_argument('--rates', default='100,500', help='node rates, Hz (100,500)')
    parser.add_argument('--input-hz', type=float, default=1000.0, help='JointState rate (1000)')
    parser.add_argument('--tick-wait', default='sleep,spin',
                        help="the node's tick_wait values to run, each at every rate "
                             '(sleep,spin)')
    parser.add_argument('--no-pin', dest='pin', action='store_false',
                        help=f'do not pin (default: feeder and listener on CPU {LOAD_CPU}, the '
                             f"node's tick thread on CPU {NODE_CPU} with its cpu_affinity)")
    parser.add_argument('--markers-every-tick', action='store_true',
                        help='marker_rate_hz 0: MarkerArray with every tick (default: 30 Hz)')
    parser.add_argument('--hog', action='store_true',
                        help='run one CPU-bound process beside the node for the whole run')
    parser.add_argument('--realtime-priority', default='0',
                        help="the node's realtime_priority values to run, each with every case "
                             '(0 = SCHED_OTHER; e.g. 0,80)')
    parser.add_argument('--node-priority', type=fifo_priority, default=0,
                        help='start the node process under SCHED_FIFO at this priority (as '
                             '`chrt -f`: every thread, DDS\'s receive threads included; '
                             '0 = SCHED_OTHER)')
    parser.add_argument('--feeder-priority', type=fifo_priority, default=0,
                        help='run the feeder under SCHED_FIFO at this priority, as a '
                             "controller's real-time loop (0 = SCHED_OTHER)")
    args = parser.parse_args(argv)
    problem = node_unavailable('bench_node')
    if problem:
        print(problem, file=sys.stderr)
        return 2
    extra = ['-p', 'marker_rate_hz:=0.0'] if args.markers_every_tick else []
    print(f'monitor node, 6-joint arm, {args.input_hz:g} Hz JointState input, '
          f'{args.duration:g} s per rate, {os.cpu_count()} CPUs, load average '
          f'{os.getloadavg()[0]:.2f} at start' + (', markers every tick' if extra else '')
          + (f', tick thread pinned to CPU {NODE_CPU}, feeder and listener to CPU {LOAD_CPU}'
             if args.pin else '') + (', one CPU-bound process beside it' if args.hog else '')
          + (f', the feeder under SCHED_FIFO {args.feeder_priority}'
             if args.feeder_priority else ''))
    columns = [('tick_wait', 'tick_wait', 's'), ('rt prio', 'realtime_priority', 'd'),
               ('rate Hz', 'rate_hz', '.0f'), ('node in/s', 'node_received_hz', '.1f'),
               ('node out/s', 'node_published_hz', '.1f'),
               ('published/s', 'published_hz', '.1f'),
               ('markers/s', 'markers_hz', '.1f'),
               ('short', 'unpublished_ticks', 'd'), ('dropped', 'dropped_ticks', 'd'),
               ('lat p50 ms', 'node_p50_ms', '.3f'), ('lat p99 ms', 'node_p99_ms', '.3f'),
               ('lat max ms', 'node_max_ms', '.2f'), ('end p50 ms', 'end_p50_ms', '.3f'),
               ('end p99 ms', 'end_p99_ms', '.3f'), ('busy p50', 'busy_p50_ms', '.3f'),
               ('busy p99', 'busy_p99_ms', '.3f'), ('e2e p50', 'e2e_p50_ms', '.3f'),
               ('e2e p99', 'e2e_p99_ms', '.3f'), ('CPU %', 'cpu_percent', '.1f'),
               ('feeder CPU', 'feeder_cpu_percent', '.1f'),
               ('listener CPU', 'listener_cpu_percent', '.1f'), ('policy', 'policy', 's')]
    print(' '.join(f'{title:>11s}' for title, _, _ in columns))
    cases = [(wait, float(rate), int(priority)) for priority in args.realtime_priority.split(',')
             for wait in args.tick_wait.split(',') for rate in args.rates.split(',')]
    hog = start_hog() if args.hog else None
    results = []
    try:
        for wait, rate, priority in cases:
            r = run_case(rate, args.input_hz, args.duration,
                         extra_args=extra + ['-p', f'tick_wait:={wait}',
                                             '-p', f'realtime_priority:={priority}'],
                         pin=args.pin and os.cpu_count() > NODE_CPU,
                         feeder_priority=args.feeder_priority,
                         node_priority=args.node_priority)
            r.update(tick_wait=wait, realtime_priority=priority, load=os.getloadavg()[0])
            results.append(r)
            print(' '.join(f'{r[key]:>11{fmt}}' if key in r else f'{"-":>11s}'
                           for _, key, fmt in columns), flush=True)
    finally:
        if hog is not None:
            hog[1].set()
            hog[0].join(timeout=10)
    print(f'load average {os.getloadavg()[0]:.2f} at end')
    print_summary(results, args)
    return 0


def print_summary(results, args):
    """The compact table: one line per case, the figures the targets name."""
    print(f'\nsummary ({args.input_hz:g} Hz input, {args.duration:g} s per case'
          f'{", one CPU-bound process beside the node" if args.hog else ""}; load average after '
          f'each case; figures under load are upper bounds)')
    print('| tick_wait | rate | policy | received/s (node) | published/s (node / listener) | '
          'dropped | lat p99 ms | e2e p99 ms | load |')
    print('|---|---|---|---|---|---|---|---|---|')
    for r in results:
        print(f"| {r['tick_wait']} | {r['rate_hz']:.0f} Hz | {r['policy']} | "
              f"{r['node_received_hz']:.1f} | {r['node_published_hz']:.1f} / "
              f"{r['published_hz']:.1f} | {r['dropped_ticks']} | "
              f"{r.get('node_p99_ms', float('nan')):.2f} | "
              f"{r.get('e2e_p99_ms', float('nan')):.2f} | {r['load']:.2f} |")


if __name__ == '__main__':
    sys.exit(main())
