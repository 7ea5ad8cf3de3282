"""Handlers of the bag sub-commands (`replay`, `play`, `record`, `check`); their arguments are
defined in `uwarm_manip.apps.cli`, which also loads the arm (`args.arm_model`) and parses --current.
Bad input raises BagError (one line, exit 2)."""
import sys
import threading

from .source import BagError


def run_replay(args):
    from .replay import replay
    arm = args.arm_model
    if not (args.out or args.csv or args.plot):
        print('uwarm-manip replay: no --out, --csv or --plot given: evaluating only',
              file=sys.stderr)
    summary = replay(args.bag, arm, topic=args.topic, out=args.out, csv=args.csv,
                     plot=args.plot, every=args.every, current=args.current, jobs=args.jobs)
    print(f'replayed {summary.samples} samples of {args.bag} in {summary.seconds:.2f} s '
          f'({summary.rate:,.0f} samples/s)' + (f', {summary.rejected} rejected'
                                                  if summary.rejected else ''))
    for path in summary.outputs:
        print(f'wrote {path}')
    return 0


def run_check(args):
    from .check import check
    from ..ros.topics import OutputConfig
    arm = args.arm_model
    if not args.tol >= 0.0:
        raise BagError(f'--tol: must be >= 0, got {args.tol}')
    try:
        config = OutputConfig.for_arm(arm, node_name=args.node, namespace=args.namespace)
    except ValueError as exc:
        raise BagError(str(exc)) from None
    report = check(args.bag, arm, topic=args.topic, config=config)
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
    rclpy.init()
    node = rclpy.create_node('uwarm_bag_play')
    try:
        player = BagPlayer(node, args.bag, topic=args.topic, rate=args.rate, loop=args.loop)
        player.wait_for_subscribers(args.wait)      # publishing needs no spinning
        count = player.run()
        print(f'published {count} JointState messages on {player.publisher.topic_name}')
        return 0
    except KeyboardInterrupt:
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def run_record(args):
    import signal

    import rclpy
    from ..files.atomic import AtomicOutputs
    from .output import McapBagWriter, check_mcap_target
    from .record import Recorder
    check_mcap_target(args.output, '-o')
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

