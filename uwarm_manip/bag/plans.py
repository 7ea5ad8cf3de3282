"""The JointTrajectory messages of a bag topic as plans of an arm (issue 22).

Each message becomes a `Plan` or, when the controller's rules refuse it, the one-line reason;
the bag itself (missing, damaged, the topic absent or of another type) raises BagError.
"""
from dataclasses import dataclass

from ..inputs.plans import plan_from_message
from ..model.spline import Plan, PlanError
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
