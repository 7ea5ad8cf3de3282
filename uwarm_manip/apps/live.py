"""A live run in one process: the monitor node fed by a bag player, recorded to MCAP.

Used by `make demo --live`-style runs and the round-trip tests: it starts the node (the same
class `uwarm-manip monitor` runs), a BagPlayer and a Recorder on one executor, waits for
discovery, plays the bag, lets the last tick arrive, and finishes the recording.
"""
import threading
import time

WAIT_S = 10.0        # discovery / first output timeouts
SETTLE_S = 0.5       # after the last input, time for the last tick to be recorded


def _wait_for(predicate, what, timeout=WAIT_S):
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise TimeoutError(f'timed out after {timeout:g} s waiting for {what}')
        time.sleep(0.02)


def record_live_run(bag, target, arm_file, rate=1.0, topic='/joint_states', parameters=(),
                    namespace=''):
    """Play `bag` into a fresh monitor node (in `namespace`, its input then
    `<namespace>/joint_states`) and record its input (with the vehicle's IMU and odometry
    topics the bag has, played beside it) and output to `target` (.mcap, written atomically).
    `arm_file` None: the arm comes from `parameters` (robot_description and
    hydrodynamics_file). parameters: extra (name, value) node parameters. Returns {topic:
    messages recorded} and the node's latency summary line."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from ..bag.output import McapBagWriter
    from ..bag.play import BagPlayer
    from ..bag.record import Recorder
    from ..files.atomic import AtomicOutputs
    from ..ros.node import ManipulabilityMonitor
    from ..ros.topics import output_topics
    context = rclpy.Context()
    rclpy.init(context=context)
    nodes: list[Node] = []
    executor, thread = None, None
    try:
        overrides = [Parameter('arm_file', value=str(arm_file))] if arm_file else []
        overrides += [Parameter(name, value=value) for name, value in parameters]
        monitor = ManipulabilityMonitor(context=context, parameter_overrides=overrides,
                                        namespace=namespace or None)
        input_topic = monitor.resolve_topic_name('joint_states')
        nodes.append(monitor)
        outputs_wanted = list(output_topics(monitor.settings.output))
        recorder_node = rclpy.create_node('uwarm_live_recorder', context=context)
        player_node = rclpy.create_node('uwarm_live_player', context=context)
        nodes += [recorder_node, player_node]
        executor = SingleThreadedExecutor(context=context)
        for node in nodes:
            executor.add_node(node)
        thread = threading.Thread(target=executor.spin, daemon=True)
        thread.start()
        with AtomicOutputs() as outputs:
            writer = McapBagWriter(outputs.scratch(target))
            player = BagPlayer(player_node, bag, topic=topic, rate=rate,
                               publish_topic=input_topic)
            vehicle = [name for name in player.published if name != input_topic]
            recorder = Recorder(recorder_node, writer, [input_topic] + vehicle + outputs_wanted)
            _wait_for(lambda: set(recorder.counts) >= set(outputs_wanted), 'node output topics')
            if not player.wait_for_subscribers(WAIT_S):
                raise TimeoutError(f'nobody subscribed to {input_topic}')
            _wait_for(lambda: all(t in recorder.counts for t in [input_topic] + vehicle),
                      'the recorder on the inputs')
            player.run()
            _wait_for(lambda: monitor.published_ticks > 0, 'the first node output')
            time.sleep(SETTLE_S)
            recorder.stop()
            counts = dict(recorder.counts)
            writer.close(outputs.add(target))
        return counts, monitor.latency_summary()
    finally:
        if executor is not None:
            executor.shutdown()
        if thread is not None:
            thread.join(timeout=5.0)
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=context)
