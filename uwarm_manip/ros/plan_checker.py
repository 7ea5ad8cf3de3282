"""The monitor's plan checks (issue 22): JointTrajectory plans on `plan_topic`, checked from the
latest JointState, the water current and the vehicle's state, off the tick thread.

A plan arrives on the executor (a raw subscription: no deserialization in the node process);
the node's state is read without a lock (a copy of the tick thread's latest sample, with the arm
it was taken for, and vehicle state, each replaced whole by that thread; the executor's water
current) and the serialized plan goes to one worker process (`plan_messages.
check_serialized`, spawned at start-up), which deserializes, checks and serializes the outputs;
the node publishes the bytes that come back. The node process thus never holds the GIL for
longer than a dictionary look-up per plan, and the 1 kHz tick thread is not delayed. One plan is
checked at a time; of the plans that arrive meanwhile only the latest is kept (`skipped` counts
the others). A worker that dies is started again and the plan reported as refused.
"""
import multiprocessing
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Bool, Float64
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from .plan_messages import MAX_PLAN_BYTES, PlanTarget, check_serialized, refused
from .topics import DIAGNOSTICS_TOPIC

PLAN_QOS = QoSProfile(depth=2, reliability=ReliabilityPolicy.RELIABLE)
OUTPUT_DEPTH = 10
PLAN_DT_S = 0.01            # the checks' sampling step, s


def _ready():
    """The worker's first task: its imports are done when this returns."""
    return True


class PlanChecker:
    """Plan checks of `node` (a ManipulabilityMonitor) on `topic`. `checked`, `refused`,
    `skipped` count the plans; `last` is the last PlanReport."""

    def __init__(self, node, topic):
        self._node = node
        self._guard = threading.Lock()
        self._busy = False            # a plan is with the worker
        self._pending = None
        self.checked = self.refused = self.skipped = 0
        self.last = None
        prefix = node.get_fully_qualified_name()
        self._target = PlanTarget(prefix, node.settings.output.base_frame,
                                  node.settings.output.hardware_id)
        target = self._target
        self._publishers = {
            target.topic('feasible'): node.create_publisher(Bool, target.topic('feasible'),
                                                            OUTPUT_DEPTH),
            target.topic('slowdown'): node.create_publisher(Float64, target.topic('slowdown'),
                                                            OUTPUT_DEPTH),
            target.topic('worst_torque_ratio'): node.create_publisher(
                Float64, target.topic('worst_torque_ratio'), OUTPUT_DEPTH),
            target.topic('path'): node.create_publisher(MarkerArray, target.topic('path'),
                                                        OUTPUT_DEPTH),
            DIAGNOSTICS_TOPIC: node.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC,
                                                     OUTPUT_DEPTH)}
        self._pool = self._start_pool()
        self.subscription = node.create_subscription(JointTrajectory, topic, self._take,
                                                     PLAN_QOS, raw=True)

    @staticmethod
    def _start_pool():
        pool = ProcessPoolExecutor(max_workers=1,
                                   mp_context=multiprocessing.get_context('spawn'))
        pool.submit(_ready)
        return pool

    @property
    def busy(self):
        return self._busy

    def _snapshot(self):
        """(arm, start, inputs) from the node's state now."""
        node = self._node
        state = node.inputs
        sample, vehicle = state.latest, state.vehicle_state     # each read once
        arm = state.arm if sample is None else sample.arm
        start = None if sample is None else (sample.q.copy(), sample.qd.copy())
        inputs = {'current': node.configuration.water_current}
        if vehicle is not None:
            inputs.update(gravity=vehicle.gravity, base_twist=vehicle.base_twist,
                          base_accel=vehicle.base_accel)
        return arm, start, inputs

    def _take(self, raw):
        """A serialized plan from the executor: queued for the worker."""
        if len(raw) > MAX_PLAN_BYTES:
            self._report(refused(self._target, f'message of {len(raw)} bytes, more than the '
                                               f'{MAX_PLAN_BYTES} accepted'))
            return
        arm, start, inputs = self._snapshot()
        if arm is None:
            self._report(refused(self._target, 'no arm yet (waiting for robot_description)'))
            return
        job = (bytes(raw), arm, start, inputs)
        with self._guard:
            if self._busy:
                self.skipped += self._pending is not None
                self._pending = job
                return
            self._busy = True
        self._launch(job)

    def _launch(self, job):
        """Submit `job` (raw, arm, start, inputs) to the worker; `_done` follows (at once if
        the future is already done: no lock is held here)."""
        raw, arm, start, inputs = job
        try:
            future = self._pool.submit(check_serialized, raw, arm, self._target, start, inputs,
                                       PLAN_DT_S)
        except (BrokenProcessPool, RuntimeError):
            self._pool = self._start_pool()
            future = self._pool.submit(check_serialized, raw, arm, self._target, start, inputs,
                                       PLAN_DT_S)
        future.add_done_callback(self._done)

    def _done(self, future):
        """A check finished (in the pool's thread): publish its outputs, start the next."""
        if future.cancelled():
            return
        try:
            report = future.result()
        except BrokenProcessPool:
            report = refused(self._target, 'the plan checker process died; started again')
            self._pool = self._start_pool()
        except Exception as exc:       # a defect: reported, the node goes on
            report = refused(self._target, f'plan check failed: {type(exc).__name__}: {exc}')
        self._report(report)
        with self._guard:
            job, self._pending = self._pending, None
            if job is None:
                self._busy = False
                return
        self._launch(job)

    def _report(self, report):
        for topic, data in report.outputs:
            self._publishers[topic].publish(data)
        if report.feasible is None:
            self.refused += 1
        else:
            self.checked += 1
        self.last = report
        self.last_time = time.monotonic()

    def stop(self):
        """End the worker (plans in progress are dropped)."""
        self._pool.shutdown(wait=False, cancel_futures=True)
