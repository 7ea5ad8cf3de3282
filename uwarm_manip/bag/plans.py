"""The JointTrajectory messages of a bag topic as plans of an arm, and their checks (issue 22).

Each message becomes a `Plan` or, when the controller's rules refuse it, the one-line reason;
the bag itself (missing, damaged, the topic absent or of another type) raises BagError.
`check_recorded_plans` checks them all as `plan-check` does (the first point held when a plan
starts later: a bag's JointStates are not matched to the plan here) for `replay` and `review`,
which report them beside the measured run.
"""
from dataclasses import dataclass

from ..inputs.plans import plan_from_message
from ..model.plan import check_plan, verdict
from ..model.spline import Plan, PlanError
from .errors import BagContentError
from .source import iter_messages, open_bag, topic_connections

TRAJECTORY_TYPE = 'trajectory_msgs/msg/JointTrajectory'


@dataclass(frozen=True)
class RecordedPlan:
    """A plan recorded on a topic: its log time (s since the epoch), its index on the topic,
    the Plan or None, and the reason it was refused ('' when accepted)."""
    stamp: float
    index: int
    plan: Plan | None
    problem: str = ''


def read_plans(path, topic, arm):
    """Every JointTrajectory on `topic` of the bag at `path`, in log-time order, as
    RecordedPlan of `arm`."""
    reader = open_bag(path)
    try:
        connections = topic_connections(reader, path, topic, TRAJECTORY_TYPE)
        out = []
        for k, (log_ns, msg) in enumerate(iter_messages(reader, path, connections)):
            try:
                out.append(RecordedPlan(log_ns * 1e-9, k, plan_from_message(msg, arm)))
            except PlanError as exc:
                out.append(RecordedPlan(log_ns * 1e-9, k, None, str(exc)))
        return out
    finally:
        reader.close()


@dataclass(frozen=True)
class PlanOutcome:
    """A recorded plan checked: its index on the topic, log time (s), feasible in water and
    in air (None when refused), the water slow-down, the worst water torque ratio, and the
    verdict in words (or why it was refused)."""
    index: int
    stamp: float
    feasible_water: bool | None
    feasible_air: bool | None
    slowdown: float | None
    worst_torque_ratio: float | None
    text: str

    @property
    def infeasible(self):
        """Not feasible in water, or refused."""
        return self.feasible_water is not True

    def line(self):
        return f'plan #{self.index} (log time {self.stamp:.3f} s): {self.text}'


def check_recorded_plans(path, topic, arm, current=None, dt=0.01, missing_ok=False):
    """The PlanOutcome of every JointTrajectory on `topic` of the bag at `path` (current: m/s,
    base frame, None: the arm file's). missing_ok: a bag without the topic has no plans (else
    BagContentError)."""
    try:
        recorded = read_plans(path, topic, arm)
    except BagContentError:
        if missing_ok:
            return []
        raise
    out = []
    for r in recorded:
        if r.plan is None:
            out.append(PlanOutcome(r.index, r.stamp, None, None, None, None,
                                   f'refused: {r.problem}'))
            continue
        try:
            check = check_plan(arm, r.plan, current=current, dt=dt)
        except ValueError as exc:
            out.append(PlanOutcome(r.index, r.stamp, None, None, None, None, f'refused: {exc}'))
            continue
        water, air = check.media['water'], check.media['air']
        out.append(PlanOutcome(r.index, r.stamp, bool(water.feasible), bool(air.feasible),
                               water.slowdown, float(water.worst.ratio), verdict(check)))
    return out
