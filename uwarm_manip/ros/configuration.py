"""What the monitor's executor hands its tick thread: one immutable snapshot, swapped whole.

The executor owns the parameters and their services, the low-rate inputs (the water_current
topic, the arms the description thread built from /robot_description) and the publishers; the
tick thread owns the fast inputs, the evaluation and the publication (`ros.monitor_tick`). Every
change the executor makes is a new `Configuration` (`dataclasses.replace` of the one in force)
assigned to one attribute of the node: an assignment of a reference, atomic in CPython. The
tick thread reads that attribute once per message and once per tick (`MonitorTick.adopt`), so
a tick sees the old snapshot or the new one, never a mix, and takes no lock. The executor is
the only writer (the description thread hands its arms over to the executor through a queue),
so a read-modify-write of the snapshot needs no lock either.

The functions below make the executor's changes: a water_current message checked (`with_current`),
a publisher with incompatible QoS counted, a robot_description refused.
"""
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

import numpy as np

from ..inputs.joint_states import shorten
from .decoding import current_vector
from .parameters import MonitorSettings

NO_COUNTS: Mapping[str, int] = MappingProxyType({})


@dataclass(frozen=True)
class Configuration:
    """One snapshot of what the executor decides. `generation`: 0 at start-up, one more with
    each change (the tick thread reports the one it adopted; publishers retired by a change
    are destroyed once it has, `publishing.Publishers`). `settings`: the MonitorSettings in
    force; `arm`: the arm as built (its locked joints at their defaults; the tick thread folds
    them at their latest values), None while the node waits for its robot_description;
    `publishers`: topic -> rclpy Publisher of the outputs. The low-rate inputs: `current`, the
    water_current topic's last accepted vector (m/s, base frame, read-only; None: none came,
    the parameter is used), `rejected_current` the messages refused. The executor's counts for
    the diagnostics: `incompatible_qos` (topic -> publishers whose QoS a subscription cannot
    match; `last_incompatible_qos` '<topic>: <policy>'), `descriptions_refused` and
    `last_description_error`, `waiting_for` (what the node waits for before it can evaluate,
    '' once it has an arm)."""
    settings: MonitorSettings
    arm: Any
    publishers: Mapping[str, Any]
    generation: int = 0
    current: np.ndarray | None = None
    rejected_current: int = 0
    incompatible_qos: Mapping[str, int] = field(default_factory=lambda: NO_COUNTS)
    last_incompatible_qos: str = ''
    descriptions_refused: int = 0
    last_description_error: str = ''
    waiting_for: str = ''

    def changed(self, **changes: Any) -> 'Configuration':
        """The next snapshot: these fields changed, the generation one more."""
        return replace(self, generation=self.generation + 1, **changes)

    @property
    def water_current(self) -> np.ndarray:
        """The water current in use (m/s, base frame): the topic's if one came, else the
        parameter's."""
        return self.current if self.current is not None else self.settings.water_current

    def status_fields(self) -> dict:
        """The MonitorStatus fields the executor owns."""
        return dict(current_source='parameter' if self.current is None else 'topic',
                    rejected_current=self.rejected_current,
                    incompatible_qos=sum(self.incompatible_qos.values()),
                    last_incompatible_qos=self.last_incompatible_qos,
                    descriptions_refused=self.descriptions_refused,
                    last_description_error=self.last_description_error,
                    waiting_for=self.waiting_for)


def with_current(config: Configuration, data: bytes) -> tuple[Configuration, str | None]:
    """(next snapshot, problem) for one serialized geometry_msgs/Vector3Stamped water current
    (m/s, in the arm's base frame): the vector in force, or counted as refused with the
    reason (its frame must be the arm's base frame when it names one; no tf lookup)."""
    try:
        frame, values = current_vector(data)
    except ValueError as exc:
        problem: str | None = str(exc)
    else:
        vector = np.array(values, dtype=float)
        problem = config.settings.limits.check_current(vector, 'vector')
        arm = config.arm
        if problem is None and frame and arm is not None and frame != arm.base_frame:
            problem = (f'header.frame_id {shorten(frame, 60)!r} is not the arm base frame '
                       f'{arm.base_frame!r} (no tf lookup is done)')
    if problem:
        return config.changed(rejected_current=config.rejected_current + 1), problem
    vector.setflags(write=False)
    return config.changed(current=vector), None


def with_incompatible_qos(config: Configuration, topic: str, policy: str,
                          count: int) -> tuple[Configuration, bool]:
    """(next snapshot, first): `count` more publishers of `topic` offer a QoS its
    subscription cannot match (the last incompatible policy: `policy`); `first`: the first
    time for `topic` (log it once)."""
    counts = dict(config.incompatible_qos)
    first = topic not in counts
    counts[topic] = counts.get(topic, 0) + count
    return config.changed(incompatible_qos=MappingProxyType(counts),
                          last_incompatible_qos=f'{topic}: {policy}'), first


def with_refused_description(config: Configuration, problem: str,
                             topic: str) -> Configuration:
    """The next snapshot after a robot_description from `topic` was not used because of
    `problem` (cut to ERROR_CHARS characters for the diagnostics)."""
    error = shorten(problem)
    waiting = config.waiting_for if config.arm is not None else (
        f'a usable robot_description on topic {topic} (the last one: {error})')
    return config.changed(descriptions_refused=config.descriptions_refused + 1,
                          last_description_error=error, waiting_for=waiting)
