"""`uwarm-manip replay`: evaluate every JointState of a bag offline, through the one pipeline
(`pipeline`: read -> decode -> sequence -> evaluate, in chunks and batches, decoding and
evaluating in worker processes).

Outputs, each optional: a rosbag2 MCAP file with exactly the live node's topics, types and
messages (those `ros.messages.build_messages` builds, serialized a chunk at a time by the
compiled message layer and written by the mcap library's C++ writer; stamped with the input
stamps, markers on every `every`-th sample), a CSV with one row per sample, and a PNG plot.
All are written to temporary names and renamed only when the whole bag has been processed; an
output that is an input (the bag, the arm's files), a device, a FIFO or a directory is refused
before anything is read.
"""
import os
import sys
import time
from collections.abc import Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from ..description.arm import Arm
from ..files.atomic import AtomicOutputs
from ..inputs.joint_states import DEFAULT_LIMITS
from ..ros.message_definitions import message_definitions
from ..ros.topics import OutputConfig, output_topics
from .errors import BagOptionError, BagOutputError
from .output import McapBagWriter, check_mcap_target, check_target
from .pipeline import Products, csv_header, results
from .plans import check_recorded_plans
from .plot import SeriesKeeper, write_plot
from .progress import Progress
from .samples import Sequencer
from .source import DEFAULT_CHUNK, JointStateSource
from .vehicle import VehicleStates, VehicleTopics, vehicle_source

NODE_QOS_DEPTH = 10     # the node's publishers: reliable, volatile, keep last 10 (rclpy default)
# rosbags_qos(rclpy.qos.QoSProfile(depth=NODE_QOS_DEPTH)), written out (test_bag_replay checks
# it): the replaying process then never imports rclpy, so its workers may be forked
# (pipeline.Stages), which starts them far faster than spawning them
NODE_QOS = Qos(QosHistory.KEEP_LAST, NODE_QOS_DEPTH, QosReliability.RELIABLE,
               QosDurability.VOLATILE, QosTime(0, 0), QosTime(0, 0), QosLiveliness.SYSTEM_DEFAULT,
               QosTime(0, 0), False)


@dataclass
class ReplaySummary:
    samples: int
    rejected: int
    seconds: float
    outputs: tuple
    plans: tuple = ()          # bag.plans.PlanOutcome of the plans on plan_topic

    @property
    def rate(self):
        return self.samples / self.seconds if self.seconds > 0 else float('inf')


def default_jobs():
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity')
               else (os.cpu_count() or 1))


def open_output_bag(staging, config):
    """An McapBagWriter (in the scratch directory `staging`) with every topic the node
    publishes declared, with the node's QoS (NODE_QOS) and the installed message packages'
    definitions (`ros.message_definitions`: those of rosbags' Jazzy type store for Jazzy's
    packages, without loading it); BagOutputError if a package's .msg file is missing."""
    topics = output_topics(config)
    try:
        found = message_definitions(sorted(set(topics.values())))
    except LookupError as exc:          # the message packages are not where they were built
        raise BagOutputError(f'--out: {exc}') from None
    writer = McapBagWriter(staging)
    for topic, msgtype in topics.items():
        writer.add_topic(topic, msgtype, [NODE_QOS], found[msgtype])
    return writer


def replay(bag: str | os.PathLike, arm: Arm, topic: str = '/joint_states',
           out: str | None = None, csv: str | None = None, plot: str | None = None,
           every: int = 1, current: Sequence[float] | None = None, jobs: int | None = None,
           chunk_size: int = DEFAULT_CHUNK, config: OutputConfig | None = None,
           quiet: bool = False, inputs: Sequence[str] = (),
           vehicle: VehicleTopics | None = None,
           plan_topic: str | None = None) -> ReplaySummary:
    """Replay `bag` through the model for `arm` (an Arm); returns a ReplaySummary.
    `inputs`: further files read (the arm's), which no output may be. `vehicle` (a
    bag.vehicle.VehicleTopics): the bag's IMU / odometry topics give the arm base's gravity,
    twist and acceleration at each JointState stamp (None: a still base). Raises BagError for
    bad input or an output that cannot be written (nothing is written then). `plan_topic`: every
    JointTrajectory recorded there is checked too (`bag.plans.check_recorded_plans`; the
    summary's `plans`)."""
    if every < 1:
        raise BagOptionError(f'--every: must be a positive number of samples, got {every}')
    if jobs is not None and jobs < 1:
        raise BagOptionError(f'--jobs: must be a positive number of processes, got {jobs}')
    problem = current is not None and DEFAULT_LIMITS.check_current(current, 'the current')
    if problem:                  # the node refuses the same current (its max_water_current)
        raise BagOptionError(f'--current: {problem}')
    read = (bag, *inputs)
    if out:
        check_mcap_target(out, '--out', read, (csv, plot))
    for option, target, others in (('--csv', csv, (plot,)), ('--plot', plot, ())):
        if target:
            check_target(target, option, read, others)
    started = time.perf_counter()
    plans = tuple(check_recorded_plans(bag, plan_topic, arm, current)) if plan_topic else ()
    vehicle = vehicle if vehicle is not None and vehicle.used else None
    try:
        samples, rejected = _replay(bag, arm, topic, out, csv, plot, every, current, jobs,
                                    chunk_size, config, quiet, vehicle)
    except OSError as exc:          # e.g. the disk filled up while writing
        written = ', '.join(p for p in (out, csv, plot) if p)
        raise BagOutputError(f'writing {written}: {exc.strerror or exc}') from None
    elapsed = time.perf_counter() - started
    return ReplaySummary(samples, rejected, elapsed, tuple(p for p in (out, csv, plot) if p),
                         plans)


def _replay(bag, arm, topic, out, csv, plot, every, current, jobs, chunk_size, config, quiet,
            vehicle):
    """(samples, rejected) of `replay`, its outputs written."""
    with JointStateSource(bag, topic, arm.joint_state_names, chunk_size) as source, \
            vehicle_source(bag, vehicle) as motion, AtomicOutputs() as outputs:
        workers = jobs or default_jobs()
        if source.message_count <= 2 * chunk_size:
            workers = 1         # a pool costs more than it saves on a short bag
        if out and config is None:
            config = OutputConfig.for_arm(arm)
        products = Products(csv=bool(csv), messages=bool(out), every=every, current=current,
                            config=config)
        writer: McapBagWriter | None = None
        # opened on a thread once the workers exist (forked: no thread may run then), so its
        # setup (the message definitions and rosbags' QoS YAML, ~0.05-0.1 s) overlaps their
        # first chunks
        opening = ThreadPoolExecutor(1, thread_name_prefix='open_output') if out else None
        opened: list[Future] = []

        def open_output():
            if opening is not None:
                opened.append(opening.submit(open_output_bag, outputs.scratch(out), config))
        table = None
        if csv:
            # open across the loop below, closed in its finally
            table = Path(outputs.add(csv)).open('w', newline='')  # noqa: SIM115
            table.write(','.join(csv_header(arm.joint_names, vehicle=bool(motion))) + '\n')
        keeper = SeriesKeeper() if plot else None
        progress = Progress(source.message_count, 'replay')
        states = VehicleStates(motion, arm, vehicle) if motion else None
        sequencer = Sequencer(arm.dof, arm.locked, states)
        if out:     # the message layer, imported before the workers fork (not rclpy)
            from ..ros import encoding  # noqa: F401
        samples = 0
        try:
            for result in results(source, arm, products, workers, sequencer, open_output):
                samples += len(result.stamp_ns)
                if table:
                    table.write(result.csv_text)
                if out:
                    if writer is None:
                        writer = opened[0].result()
                    for batch in result.messages:
                        writer.write_batch(batch)
                if keeper:
                    keeper.add(result.stamp_ns, result.columns)
                progress.update(samples + sequencer.rejections.total)
            progress.finish()
            if samples == 0:
                raise source.nothing_usable(sequencer.rejections)
            if writer:
                writer.close(outputs.add(out))
                writer = None
            if table:
                table.close()
                table = None
            if keeper:
                write_plot(keeper, outputs.add(plot), f'{arm.name}: {Path(bag).name}')
        finally:
            if opening is not None:
                opening.shutdown()      # an opening still under way finishes
                if writer is None and opened and opened[0].exception() is None:
                    writer = opened[0].result()
            if writer:
                writer.abort()
            if table:
                table.close()
        rejected = sequencer.rejections.total
        if rejected and not quiet:
            print(f'uwarm-manip replay: warning: {sequencer.rejections.summary()}',
                  file=sys.stderr)
        if states is not None and not quiet:
            for line in states.report():
                print(f'uwarm-manip replay: warning: {line}', file=sys.stderr)
    return samples, rejected
