"""Handlers of the bag sub-commands (`replay`, `play`, `record`, `check`); their arguments are
defined in `uwarm_manip.cli`. Bad input raises the CLI's UsageError (exit 2)."""
import sys
import threading

from .source import BagError


def _usage(exc):
    from ..cli import UsageError
    return UsageError(str(exc))


def _arm(args):
    from ..cli import load_arm_from_args
    from ..paths import resolve_user_path
    if getattr(args, 'arm', None):
        args.arm = resolve_user_path(args.arm)
    return load_arm_from_args(args)


def _current(args, arm):
    if args.current is None:
        return None
    from ..cli import UsageError, _floats
    values = _floats(args.current, '--current')
    if len(values) != 3:
        raise UsageError(f'--current: expected 3 values (x, y, z m/s), got {len(values)}')
    return tuple(values)


def run_replay(args):
    from .replay import replay
    arm = _arm(args)
    current = _current(args, arm)
    if not (args.out or args.csv or args.plot):
        print('uwarm-manip replay: no --out, --csv or --plot given: evaluating only',
              file=sys.stderr)
    try:
        summary = replay(args.bag, arm, topic=args.topic, out=args.out, csv=args.csv,
                         plot=args.plot, every=args.every, current=current, jobs=args.jobs)
    except BagError as exc:
        raise _usage(exc) from None
    print(f'replayed {summary.samples} samples of {args.bag} in {summary.seconds:.2f} s '
          f'({summary.rate:,.0f} samples/s)' + (f', {summary.rejected} rejected'
                                                  if summary.rejected else ''))
    for path in summary.outputs:
        print(f'wrote {path}')
    return 0


def run_check(args):
    from .check import check
    arm = _arm(args)
    if not args.tol >= 0.0:
        raise _usage(f'--tol: must be >= 0, got {args.tol}')
    try:
        from ..ros.messages import OutputConfig
        config = OutputConfig.for_arm(arm, node_name=args.node, namespace=args.namespace)
        report = check(args.bag, arm, topic=args.topic, config=config)
    except (BagError, ValueError) as exc:
        raise _usage(exc) from None
    for line in report.lines(args.tol):
        print(line)
    return 1 if report.failed(args.tol) else 0


def _spin_in_thread(node):
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    return executor, thread


def run_play(args):
    import rclpy
    from .play import BagPlayer
    if not args.rate > 0.0:
        raise _usage(f'--rate: must be positive, got {args.rate}')
    rclpy.init()
    node = rclpy.create_node('uwarm_bag_play')
    try:
        try:
            player = BagPlayer(node, args.bag, topic=args.topic, rate=args.rate, loop=args.loop)
        except BagError as exc:
            raise _usage(exc) from None
        executor, _ = _spin_in_thread(node)
        player.wait_for_subscribers(args.wait)
        count = player.run()
        print(f'published {count} JointState messages on {player.publisher.topic_name}')
        executor.shutdown()
        return 0
    except KeyboardInterrupt:
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def run_record(args):
    import signal

    import rclpy
    from .output import AtomicOutputs, McapBagWriter, check_mcap_target
    from .record import Recorder
    try:
        check_mcap_target(args.output, '-o')
    except BagError as exc:
        raise _usage(exc) from None
    stop = threading.Event()
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    node = rclpy.create_node('uwarm_bag_record')
    try:
        with AtomicOutputs() as outputs:
            writer = McapBagWriter(outputs.scratch(args.output))
            recorder = Recorder(node, writer, args.topics)
            executor, thread = _spin_in_thread(node)
            print(f'recording {", ".join(args.topics) or "all topics"} to {args.output} '
                  f'(Ctrl-C to stop)', file=sys.stderr)
            stop.wait(args.duration)
            recorder.stop()
            executor.shutdown()
            thread.join(timeout=2.0)
            writer.close(outputs.add(args.output))
        total = sum(recorder.counts.values())
        print(f'wrote {args.output}: {total} messages on {len(recorder.counts)} topics')
        for topic, why in sorted(recorder.skipped.items()):
            print(f'  not recorded: {topic}: {why}', file=sys.stderr)
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()

