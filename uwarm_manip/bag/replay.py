"""`uwarm-manip replay`: evaluate every JointState of a bag offline, in chunks and batches.

The bag is streamed in chunks of `chunk_size` samples (bounded memory whatever its size); each
chunk is evaluated in one call of the core's batch `evaluate`, in a pool of worker processes
(results are consumed in order, at most `2 x jobs` chunks in flight). Outputs, each optional:
a rosbag2 MCAP file with exactly the live node's topics, types and messages (built by
`ros.messages.build_messages`, stamped with the input stamps, markers on every `every`-th
sample), a CSV with one row per sample, and a PNG plot. All are written to temporary names and
renamed only when the whole bag has been processed.
"""
import os
import sys
import time
from collections import deque
from dataclasses import dataclass

from .chunks import (ChunkJob, RawJob, csv_header, init_worker, run_job, run_raw_job,
                     run_worker_job, run_worker_raw_job)
from ..files.atomic import AtomicOutputs
from .output import McapBagWriter, check_mcap_target, check_target
from .progress import Progress
from .errors import BagOptionError
from .source import DEFAULT_CHUNK, JointStateSource, fill_velocities

NODE_QOS_DEPTH = 10     # the node's publishers: reliable, volatile, keep last 10 (rclpy default)


@dataclass
class ReplaySummary:
    samples: int
    rejected: int
    seconds: float
    outputs: tuple

    @property
    def rate(self):
        return self.samples / self.seconds if self.seconds > 0 else float('inf')


def default_jobs():
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity')
               else (os.cpu_count() or 1))


def ordered_results(arm, jobs, workers, raw=False, window=None):
    """ChunkResults of `jobs` (an iterator of ChunkJob, or of RawJob with `raw`) in order:
    in-process for one worker, else in a process pool with at most `window` (default
    2 x workers) chunks in flight."""
    if workers <= 1:
        for job in jobs:
            yield run_raw_job(arm, job) if raw else run_job(arm, job)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    methods = multiprocessing.get_all_start_methods()
    # fork is cheapest, but not from a process that may run DDS threads (rclpy imported)
    method = 'fork' if 'fork' in methods and 'rclpy' not in sys.modules else None
    if method is None and 'forkserver' in methods:
        method = 'forkserver'
    context = multiprocessing.get_context(method)
    window = window or 2 * workers
    pool = ProcessPoolExecutor(workers, mp_context=context, initializer=init_worker,
                               initargs=(arm,))
    pending = deque()
    try:
        for job in jobs:
            pending.append(pool.submit(run_worker_raw_job if raw else run_worker_job, job))
            if len(pending) >= window:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _velocity_estimator(arm):
    from ..inputs.joint_states import VelocityEstimator
    return VelocityEstimator(arm.dof)


def _complete(arm, result, estimator, source, csv, current):
    """A RawJob's result in order: its rejections counted, the node's velocity estimate run
    over its samples, and the chunk evaluated here if that estimate was needed."""
    chunk = result.decoded
    source.rejections.merge(chunk.rejections, chunk.first_rejection, chunk.last_rejection)
    fill_velocities(estimator, chunk)
    if result.pending:
        result = run_job(arm, ChunkJob(chunk, csv=bool(csv), current=current))
    return result


def node_output_config(arm, **overrides):
    """The OutputConfig the live node uses for `arm` by default."""
    from ..ros.topics import OutputConfig
    return OutputConfig.for_arm(arm, **overrides)


def open_output_bag(outputs, path, config):
    """An McapBagWriter with every topic the node publishes declared, with the node's QoS."""
    from rclpy.qos import QoSProfile

    from ..ros.topics import output_topics
    from .output import rosbags_qos
    writer = McapBagWriter(outputs.scratch(path))
    qos = [rosbags_qos(QoSProfile(depth=NODE_QOS_DEPTH))]
    for topic, msgtype in output_topics(config).items():
        writer.add_topic(topic, msgtype, qos)
    return writer


def replay(bag, arm, topic='/joint_states', out=None, csv=None, plot=None, every=1,
           current=None, jobs=None, chunk_size=DEFAULT_CHUNK, config=None, quiet=False):
    """Replay `bag` through the model for `arm` (an Arm); returns a ReplaySummary.
    Raises BagError for bad input (nothing is written then)."""
    if every < 1:
        raise BagOptionError(f'--every: must be a positive number of samples, got {every}')
    if jobs is not None and jobs < 1:
        raise BagOptionError(f'--jobs: must be a positive number of processes, got {jobs}')
    if out:
        check_mcap_target(out, '--out')
    for option, target in (('--csv', csv), ('--plot', plot)):
        if target:
            check_target(target, option)
    started = time.perf_counter()
    with JointStateSource(bag, topic, arm.joint_state_names, chunk_size,
                          arm.locked) as source, \
            AtomicOutputs() as outputs:
        workers = jobs or default_jobs()
        if source.message_count <= 2 * chunk_size:
            workers = 1         # a pool costs more than it saves on a short bag
        if out and config is None:
            config = node_output_config(arm)
        writer = open_output_bag(outputs, out, config) if out else None
        table = None
        if csv:
            table = open(outputs.add(csv), 'w', newline='')
            table.write(','.join(csv_header(arm.joint_names)) + '\n')
        keeper = None
        if plot:
            from .plot import SeriesKeeper
            keeper = SeriesKeeper()
        progress = Progress(source.message_count, 'replay')
        # Decode here, in order, for node messages (they need running sample indices) and for
        # locked joints (the node's running values); else decode in the workers too.
        raw = not (out or arm.locked)
        if not raw:
            jobs_iter = (ChunkJob(chunk, csv=bool(csv), messages=bool(out), every=every,
                                  current=current, config=config) for chunk in source.chunks())
        else:
            jobs_iter = (RawJob(raws, arm.joint_state_names, str(bag), source.cdr, csv=bool(csv),
                                current=current) for raws in source.raw_chunks())
            estimator = _velocity_estimator(arm)
        samples = 0
        try:
            for result in ordered_results(arm, jobs_iter, workers, raw=raw):
                if raw:
                    result = _complete(arm, result, estimator, source, csv, current)
                samples += len(result.stamp_ns)
                if table:
                    table.write(result.csv_text)
                if writer:
                    for name, stamp_ns, data in result.messages:
                        writer.write(name, stamp_ns, data)
                if keeper:
                    keeper.add(result.stamp_ns, result.columns)
                progress.update(samples + source.rejections.total)
            progress.finish()
            if writer:
                writer.close(outputs.add(out))
                writer = None
            if table:
                table.close()
                table = None
            if keeper:
                from .plot import write_plot
                write_plot(keeper, outputs.add(plot), f'{arm.name}: {os.path.basename(bag)}')
        finally:
            if writer:
                writer.abort()
            if table:
                table.close()
        if samples == 0:
            raise source.nothing_usable()
        rejected = source.rejections.total
        if rejected and not quiet:
            print(f'uwarm-manip replay: warning: {source.rejections.summary()}', file=sys.stderr)
    elapsed = time.perf_counter() - started
    return ReplaySummary(samples, rejected, elapsed, tuple(p for p in (out, csv, plot) if p))
