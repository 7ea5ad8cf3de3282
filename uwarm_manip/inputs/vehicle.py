"""The vehicle's motion as the model wants it (docs/model.md section 7), from its sensors.

Inputs, each optional, each with its own stamp (s):
- an IMU (sensor_msgs/Imu fields): orientation (x, y, z, w) of the sensor in the world (z up:
  gravity (0, 0, -g)), angular velocity (rad/s) and linear acceleration (m/s^2, the specific
  force a - g), both in the sensor frame;
- odometry (nav_msgs/Odometry fields, REP 105): orientation in its world frame and the twist
  (linear m/s, angular rad/s) in its child frame.
Each sensor frame sits at a fixed `Mount` on the vehicle: the pose of the arm's base frame in
that sensor frame. Out: in the arm's base frame, gravity g_B, the base twist [v_B; w_B] relative
to the world and the base acceleration [a_B; alpha_B] (classical) — what `evaluate` takes.

Which input gives what: attitude (gravity) from the IMU, else the odometry; w from the IMU's
gyro, else the odometry; v from the odometry (an IMU cannot tell it); a from the IMU's specific
force (a = f + g), else by differencing the odometry's v over stamps (a = dv/dt + w x v, v in
the rotating base frame); alpha by differencing w over stamps. Differences are never taken
across sources (two sensors' offsets would read as a huge acceleration). The accelerations are
low-pass filtered (first order, `cutoff_hz`): an IMU's linear acceleration is noisy and often
held between updates, and differencing amplifies noise. An input older than its timeout
(`timeout_s`: seconds, for both or {'imu': s, 'odometry': s}) counts as missing; with nothing
usable left the vehicle is taken as still, with the arm file's gravity (the documented
fallback), and `missing` names what is missing.

Hostile or broken inputs (docs/node.md, "Vehicle inputs"): a message beyond the plausibility
limits (`VehicleLimits`: speed, angular speed, acceleration) or stamped far ahead of the
receiver's clock (`FUTURE_TOLERANCE_S`) is refused at the door; a difference beyond the limits
(two samples a microsecond apart) keeps the old estimate; time going back by more than an
input's timeout (a bag loop, a restart, a sim-time reset) starts the estimate afresh and is
counted (`VehicleMotion.restarts`). Whatever passes the door, the filters stay finite and the
state within the model's input bounds.
"""
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..description.arm import Arm
from ..description.spatial import rpy_matrix
from .errors import VehicleInputError

Vector = NDArray[np.float64]
Vector3 = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]        # (x, y, z, w)
Sensor = Literal['imu', 'odometry']

GRAVITY = 9.80665                 # m/s^2, standard gravity (the world's z points up)
DEFAULT_CUTOFF_HZ = 1.0           # accelerations' low-pass corner (docs/node.md says why)
DEFAULT_TIMEOUT_S = 0.5
# A vehicle sample stamped more than this after the receiver's clock (the node's ROS time, a
# bag's log time) is refused: a glitched clock must not be adopted (s).
FUTURE_TOLERANCE_S = 5.0


@dataclass(frozen=True)
class VehicleLimits:
    """Plausibility limits of the vehicle inputs, as magnitudes of 3-vectors (the node's
    max_vehicle_* parameters). max_speed (m/s): the odometry's linear twist; max_angular_speed
    (rad/s): the IMU's gyro and the odometry's angular twist (35 rad/s is the full scale of a
    2000 deg/s MEMS gyro); max_acceleration (m/s^2): the IMU's specific force (a +-16 g
    accelerometer reads at most 157) and the acceleration differenced from the odometry;
    max_angular_acceleration (rad/s^2): the angular acceleration differenced from the angular
    velocity. No ROV comes near them; a value beyond one is a broken or hostile message."""
    max_speed: float = 20.0
    max_angular_speed: float = 35.0
    max_acceleration: float = 200.0
    max_angular_acceleration: float = 500.0


DEFAULT_VEHICLE_LIMITS = VehicleLimits()


def _magnitude(vector: Vector) -> float:
    """|vector| of a finite 3-vector, inf when it is not finite."""
    return float(np.linalg.norm(vector)) if np.isfinite(vector).all() else math.inf


def _cross(a: Vector, b: Vector) -> Vector:
    """a x b of 3-vectors (numpy's cross costs ~30x more on one pair)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def normalised_quaternion(x: float, y: float, z: float, w: float) -> Quaternion:
    """(x, y, z, w) scaled to unit length without overflow or underflow (components of 1e300
    or 1e-300 are as good as any: divided by the largest first); ValueError for a zero or
    non-finite quaternion."""
    largest = max(abs(x), abs(y), abs(z), abs(w))
    if not (largest > 0.0 and math.isfinite(largest)):
        raise ValueError('a zero quaternion is no orientation')
    x, y, z, w = x / largest, y / largest, z / largest, w / largest
    norm = math.sqrt(x * x + y * y + z * z + w * w)          # in [1, 2]
    return x / norm, y / norm, z / norm, w / norm


def quaternion_matrix(x: float, y: float, z: float, w: float) -> Vector:
    """3x3 rotation of a unit quaternion (x, y, z, w) (normalised first)."""
    x, y, z, w = normalised_quaternion(x, y, z, w)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@dataclass(frozen=True)
class Mount:
    """The arm's base frame on the vehicle as seen from a sensor frame: `rotation` (3x3, the
    base axes in sensor coordinates) and `translation` (m, the base origin in sensor
    coordinates). A rigid mount carries the sensor's motion to the base (section 7):
    w_B = R^T w, v_B = R^T (v + w x r), a_B = R^T (a + alpha x r + w x (w x r))."""
    rotation: Vector = field(default_factory=lambda: np.eye(3))
    translation: Vector = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def from_xyz_rpy(cls, xyz: ArrayLike, rpy: Sequence[float]) -> 'Mount':
        """The mount of a URDF-style origin: the base at `xyz` (m) and `rpy` (rad) in the
        sensor frame."""
        return cls(rpy_matrix(*rpy), np.asarray(xyz, dtype=float))

    @classmethod
    def from_pose(cls, pose: ArrayLike) -> 'Mount':
        """The mount of a 4x4 pose of the base in the sensor frame."""
        matrix = np.asarray(pose, dtype=float)
        return cls(matrix[:3, :3].copy(), matrix[:3, 3].copy())

    def vector(self, sensor_vector: Vector) -> Vector:
        """A free vector (gravity, angular velocity) from sensor to base coordinates."""
        return self.rotation.T @ sensor_vector

    def velocity(self, v: Vector, w: Vector) -> Vector:
        return self.rotation.T @ (v + _cross(w, self.translation))

    def acceleration(self, a: Vector, w: Vector, alpha: Vector) -> Vector:
        r = self.translation
        return self.rotation.T @ (a + _cross(alpha, r) + _cross(w, _cross(w, r)))


class LowPass:
    """First-order low-pass of a vector on irregular stamps: y += (1 - exp(-dt/tau)) (x - y),
    tau = 1 / (2 pi cutoff_hz) (0 Hz: no filtering). It starts at `initial` (None: the first
    sample passes through). Each step is a convex combination of the state and the input, so the
    state never leaves the range of the finite inputs; a non-finite input is ignored."""

    def __init__(self, cutoff_hz: float, initial: ArrayLike | None = None) -> None:
        self.tau = 1.0 / (2.0 * math.pi * cutoff_hz) if cutoff_hz > 0.0 else 0.0
        self.initial = None if initial is None else np.asarray(initial, dtype=float)
        # the state and its stamp (s), None before the first sample (set together)
        self.value: Vector | None = None
        self.stamp: float | None = None

    def update(self, stamp: float, value: ArrayLike) -> Vector | None:
        """Filter `value` at `stamp` (s); a sample not newer than the last is ignored."""
        sample = np.asarray(value, dtype=float)
        if not np.isfinite(sample).all():
            return self.value
        if self.value is None and self.initial is not None and self.tau > 0.0:
            self.value, self.stamp = self.initial.copy(), stamp
        if self.value is None or self.stamp is None or self.tau == 0.0:
            self.value, self.stamp = sample.copy(), stamp
        elif stamp > self.stamp:
            gain = 1.0 - math.exp(-(stamp - self.stamp) / self.tau)
            self.value = self.value + gain * (sample - self.value)
            self.stamp = stamp
        return self.value


@dataclass(frozen=True)
class VehicleState:
    """What `evaluate` takes (arm base frame): gravity (3,) m/s^2, base_twist (6,) [v m/s; w
    rad/s], base_accel (6,) [a m/s^2; alpha rad/s^2]; `missing`: the inputs that were expected
    but are missing or stale ('imu', 'odometry'), `still`: no usable input, the fallback."""
    gravity: Vector
    base_twist: Vector
    base_accel: Vector
    missing: tuple[Sensor, ...] = ()
    still: bool = False


@dataclass
class _Imu:
    stamp: float
    gravity: Vector | None               # base frame
    omega: Vector                        # sensor frame
    specific_force: Vector               # sensor frame


@dataclass
class _Odometry:
    stamp: float
    gravity: Vector                      # base frame
    velocity: Vector                     # base frame (the base origin's)
    omega: Vector                        # base frame


class VehicleMotion:
    """The vehicle's motion from IMU and odometry samples in stamp order (see the module
    docstring). `gravity` (3,) is the arm file's (the still-base fallback and the magnitude
    the world's gravity is given: |gravity|, default GRAVITY when the file's is 0); `expect`
    names the inputs that are configured (missing ones are reported); `limits` bound the
    differenced accelerations (a difference beyond them keeps the old estimate). A sample
    stamped more than its input's timeout before the latest one applied means that time went
    back: the estimate starts afresh, `restarts` counts it and `last_restart` says why.
    `bounds` ({'base_twist': m/s | rad/s, 'base_accel': m/s^2 | rad/s^2}, the model's input
    bounds) are a last guard: a state beyond them (a mount far from the base turning fast) is
    never returned: the estimate starts afresh (counted as a restart) and the still-base
    fallback is returned."""

    def __init__(self, gravity: ArrayLike, imu_mount: Mount = Mount(),
                 odometry_mount: Mount = Mount(), cutoff_hz: float = DEFAULT_CUTOFF_HZ,
                 timeout_s: float | dict[str, float] = DEFAULT_TIMEOUT_S,
                 expect: Iterable[str] = (), limits: VehicleLimits = DEFAULT_VEHICLE_LIMITS,
                 bounds: Mapping[str, float] | None = None) -> None:
        self.fallback_gravity = np.asarray(gravity, dtype=float)
        magnitude = float(np.linalg.norm(self.fallback_gravity))
        self.world_gravity = np.array([0.0, 0.0, -(magnitude if magnitude > 0 else GRAVITY)])
        self.imu_mount, self.odometry_mount = imu_mount, odometry_mount
        self.timeout_s: dict[str, float] = (
            dict(timeout_s) if isinstance(timeout_s, dict)
            else {'imu': timeout_s, 'odometry': timeout_s})
        self.expect = tuple(expect)
        self.limits = limits
        self.bounds = dict(bounds or {})
        self.cutoff_hz = cutoff_hz
        self.restarts = 0
        self.last_restart = ''
        self._start_afresh()

    def _start_afresh(self) -> None:
        """Forget every sample and filter state (at the start, and when time went back)."""
        self._imu: _Imu | None = None
        self._odometry: _Odometry | None = None
        self._latest: float | None = None    # stamp of the latest sample applied, s
        self._accel = LowPass(self.cutoff_hz)
        self._accel_source: Sensor | None = None     # the filter's input
        # alpha starts from rest: its first differences (two samples) are mostly noise
        self._alpha = LowPass(self.cutoff_hz, initial=np.zeros(3))
        # (source, stamp, w in base frame) for alpha
        self._omega: tuple[Sensor, float, Vector] | None = None
        # (stamp, v in base frame) for a from odometry
        self._velocity: tuple[float, Vector] | None = None

    def _restart(self, reason: str) -> None:
        self.restarts += 1
        self.last_restart = f'{reason}; the vehicle estimate starts afresh'
        self._start_afresh()

    def _arrive(self, kind: Sensor, stamp: float) -> None:
        """Book a sample of `kind` stamped `stamp`; start afresh first when it lies more than
        the input's timeout before the latest sample applied (time went back)."""
        if self._latest is not None and stamp < self._latest - self.timeout_s[kind]:
            self._restart(f'{kind} stamped {stamp:.9f} s, {self._latest - stamp:.3f} s before '
                          f'the latest vehicle sample: time went back (a bag loop, a restart, a '
                          f'sim-time reset)')
        self._latest = stamp if self._latest is None else max(self._latest, stamp)

    # -------------------------------------------------------------- inputs

    def update_imu(self, stamp: float, orientation: Sequence[float] | None,
                   angular_velocity: ArrayLike, linear_acceleration: ArrayLike) -> None:
        """An IMU sample; `orientation` (x, y, z, w) may be None (an IMU without attitude)."""
        self._arrive('imu', stamp)
        gravity = None
        if orientation is not None:
            world_to_sensor = quaternion_matrix(*orientation).T
            gravity = self.imu_mount.vector(world_to_sensor @ self.world_gravity)
        omega = np.asarray(angular_velocity, dtype=float)
        force = np.asarray(linear_acceleration, dtype=float)
        self._imu = _Imu(stamp, gravity, omega, force)
        self._update_alpha('imu', stamp, self.imu_mount.vector(omega))
        # a_sensor = f + g_sensor; carried to the base with the latest alpha
        g_sensor = (self.imu_mount.rotation @ gravity if gravity is not None
                    else self._sensor_gravity_from_odometry())
        if g_sensor is not None:
            alpha_sensor = self.imu_mount.rotation @ self._alpha_value()
            accel = self.imu_mount.acceleration(force + g_sensor, omega, alpha_sensor)
            self._filter_accel('imu', stamp, accel)

    def update_odometry(self, stamp: float, orientation: Sequence[float], linear: ArrayLike,
                        angular: ArrayLike) -> None:
        """An odometry sample: orientation (x, y, z, w) of the child frame in the world, twist in
        the child frame (the odometry's sensor frame)."""
        self._arrive('odometry', stamp)
        world_to_sensor = quaternion_matrix(*orientation).T
        mount = self.odometry_mount
        v, w = np.asarray(linear, dtype=float), np.asarray(angular, dtype=float)
        self._odometry = _Odometry(stamp, mount.vector(world_to_sensor @ self.world_gravity),
                                   mount.velocity(v, w), mount.vector(w))
        previous, self._velocity = self._velocity, (stamp, self._odometry.velocity)
        if not self._fresh(self._imu, stamp, 'imu'):   # no IMU: a and alpha from the odometry
            self._update_alpha('odometry', stamp, self._odometry.omega)
            if previous is not None and stamp > previous[0]:
                v = self._odometry.velocity
                dv = (v - previous[1]) / (stamp - previous[0])
                accel = dv + _cross(self._odometry.omega, v)
                if _magnitude(accel) <= self.limits.max_acceleration:
                    self._filter_accel('odometry', stamp, accel)

    def _filter_accel(self, source: Sensor, stamp: float, accel: Vector) -> None:
        """Low-pass the base's linear acceleration from one source; a change of source starts
        the filter afresh (never a blend of two sensors' offsets)."""
        if source != self._accel_source:
            self._accel, self._accel_source = LowPass(self.cutoff_hz), source
        self._accel.update(stamp, accel)

    def _sensor_gravity_from_odometry(self) -> Vector | None:
        if self._odometry is None:
            return None
        return self.imu_mount.rotation @ self._odometry.gravity

    def _update_alpha(self, source: Sensor, stamp: float, omega: Vector) -> None:
        """Difference successive angular velocities of one source (never across sources: two
        sensors' offsets would read as a huge angular acceleration)."""
        previous = self._omega
        self._omega = (source, stamp, omega)
        if previous is not None and previous[0] == source and stamp > previous[1]:
            alpha = (omega - previous[2]) / (stamp - previous[1])
            if _magnitude(alpha) <= self.limits.max_angular_acceleration:
                self._alpha.update(stamp, alpha)

    def _alpha_value(self) -> Vector:
        return self._alpha.value if self._alpha.value is not None else np.zeros(3)

    def _fresh(self, sample: _Imu | _Odometry | None, stamp: float, kind: Sensor) -> bool:
        """`sample` within its input's timeout of `stamp`, on either side (a sample far after
        the stamp asked for is from before time went back)."""
        return sample is not None and abs(stamp - sample.stamp) <= self.timeout_s[kind]

    # -------------------------------------------------------------- output

    def state(self, stamp: float) -> VehicleState:
        """The VehicleState at `stamp` (s) from the inputs received so far (never later ones)."""
        imu = self._imu if self._fresh(self._imu, stamp, 'imu') else None
        odometry = self._odometry if self._fresh(self._odometry, stamp, 'odometry') else None
        inputs: tuple[tuple[Sensor, _Imu | _Odometry | None], ...] = (('imu', imu),
                                                                      ('odometry', odometry))
        missing = tuple(name for name, sample in inputs
                        if name in self.expect and sample is None)
        if imu is not None:
            omega = self.imu_mount.vector(imu.omega)
        elif odometry is not None:
            omega = odometry.omega
        else:
            return self._still(missing)
        gravity = (imu.gravity if imu is not None and imu.gravity is not None
                   else odometry.gravity if odometry is not None else self.fallback_gravity)
        velocity = odometry.velocity if odometry is not None else np.zeros(3)
        source: Sensor = 'imu' if imu is not None else 'odometry'
        accel = (self._accel.value if self._accel_source == source
                 and self._accel.value is not None else np.zeros(3))
        state = VehicleState(np.array(gravity, dtype=float), np.concatenate([velocity, omega]),
                             np.concatenate([accel, self._alpha_value()]), missing)
        beyond = self._beyond_bounds(state)
        if beyond:
            self._restart(beyond)
            return self._still(missing)
        return state

    def _still(self, missing: tuple[Sensor, ...]) -> VehicleState:
        return VehicleState(self.fallback_gravity.copy(), np.zeros(6), np.zeros(6), missing,
                            still=True)

    def _beyond_bounds(self, state: VehicleState) -> str:
        """'' when the state is finite and within `bounds`, else what is not."""
        for name in ('gravity', 'base_twist', 'base_accel'):
            values = getattr(state, name)
            bound = self.bounds.get(name, math.inf)
            if not (np.isfinite(values).all() and np.abs(values).max() <= bound):
                return (f'{name} {np.array2string(values, precision=4)} is beyond the '
                        f"model's bound of +-{bound:g} (check the mounts): a still base is used")
        return ''


@dataclass(frozen=True)
class ImuSample:
    """sensor_msgs/Imu's fields: orientation (x, y, z, w) or None when the IMU gives none
    (orientation_covariance[0] == -1), angular_velocity (rad/s), linear_acceleration (m/s^2),
    frame_id the sensor frame they are given in."""
    orientation: Quaternion | None
    angular_velocity: Vector3
    linear_acceleration: Vector3
    frame_id: str = ''


@dataclass(frozen=True)
class OdometrySample:
    """nav_msgs/Odometry's fields: orientation (x, y, z, w) of the child frame in the world,
    twist linear (m/s) and angular (rad/s) in the child frame (REP 105), frame_id the child
    frame."""
    orientation: Quaternion
    linear: Vector3
    angular: Vector3
    frame_id: str = ''


class _XYZ(Protocol):
    """geometry_msgs/Vector3 (or Point)."""

    @property
    def x(self) -> float: ...

    @property
    def y(self) -> float: ...

    @property
    def z(self) -> float: ...


class _XYZW(_XYZ, Protocol):
    """geometry_msgs/Quaternion."""

    @property
    def w(self) -> float: ...


class ImuMessage(Protocol):
    """What is read of a sensor_msgs/Imu (rclpy's or rosbags' message class; its header, when
    it has one, gives the stamp and frame_id)."""

    @property
    def orientation(self) -> _XYZW: ...

    @property
    def orientation_covariance(self) -> Sequence[float]: ...

    @property
    def angular_velocity(self) -> _XYZ: ...

    @property
    def linear_acceleration(self) -> _XYZ: ...


class _Pose(Protocol):
    @property
    def orientation(self) -> _XYZW: ...


class _PoseWithCovariance(Protocol):
    @property
    def pose(self) -> _Pose: ...


class _Twist(Protocol):
    @property
    def linear(self) -> _XYZ: ...

    @property
    def angular(self) -> _XYZ: ...


class _TwistWithCovariance(Protocol):
    @property
    def twist(self) -> _Twist: ...


class OdometryMessage(Protocol):
    """What is read of a nav_msgs/Odometry (its header and child_frame_id when it has them)."""

    @property
    def pose(self) -> _PoseWithCovariance: ...

    @property
    def twist(self) -> _TwistWithCovariance: ...


def _vector3(values: Sequence[float]) -> Vector3:
    x, y, z = values
    return x, y, z


def _quaternion(values: Sequence[float]) -> Quaternion:
    x, y, z, w = values
    return x, y, z, w


def _stamp_seconds(msg: object) -> float | None:
    """The message's header stamp, s; None for a message object without a header."""
    header: Any = getattr(msg, 'header', None)
    if header is None:
        return None
    seconds: float = header.stamp.sec + header.stamp.nanosec * 1e-9
    return seconds


def imu_sample(msg: ImuMessage, limits: VehicleLimits = DEFAULT_VEHICLE_LIMITS,
               now_s: float | None = None) -> ImuSample:
    """ImuSample of a sensor_msgs/Imu (orientation normalised); VehicleInputError (a ValueError)
    naming the field when it is not finite, a zero quaternion, beyond `limits`, or the stamp
    lies more than FUTURE_TOLERANCE_S after `now_s` (the receiver's clock, s; None: not
    checked)."""
    o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
    return imu_fields_sample((o.x, o.y, o.z, o.w), msg.orientation_covariance[0],
                             (w.x, w.y, w.z), (a.x, a.y, a.z),
                             getattr(getattr(msg, 'header', None), 'frame_id', ''), limits,
                             _stamp_seconds(msg), now_s)


def imu_fields_sample(orientation: Sequence[float], covariance0: float,
                      angular: Sequence[float], linear: Sequence[float], frame_id: str,
                      limits: VehicleLimits = DEFAULT_VEHICLE_LIMITS,
                      stamp_s: float | None = None, now_s: float | None = None) -> ImuSample:
    """ImuSample of an Imu's fields (orientation x, y, z, w; orientation_covariance[0], -1:
    no orientation; angular_velocity, linear_acceleration; header.frame_id; the stamp, s),
    checked as `imu_sample` says (the compiled decoder, ros.decoding, hands the fields here)."""
    given = covariance0 != -1.0
    sample = ImuSample(_quaternion(orientation) if given else None, _vector3(angular),
                       _vector3(linear), frame_id)
    _check_finite('Imu', sample)
    _check_limit('Imu.angular_velocity', sample.angular_velocity, limits.max_angular_speed,
                 'max_vehicle_angular_speed', 'rad/s')
    _check_limit('Imu.linear_acceleration', sample.linear_acceleration, limits.max_acceleration,
                 'max_vehicle_acceleration', 'm/s^2')
    _check_stamp('Imu', stamp_s, now_s)
    if sample.orientation is None:
        return sample
    return replace(sample, orientation=_unit('Imu.orientation', sample.orientation))


def odometry_sample(msg: OdometryMessage, limits: VehicleLimits = DEFAULT_VEHICLE_LIMITS,
                    now_s: float | None = None) -> OdometrySample:
    """OdometrySample of a nav_msgs/Odometry (orientation normalised); VehicleInputError
    naming the field as `imu_sample` does."""
    o, tw = msg.pose.pose.orientation, msg.twist.twist
    return odometry_fields_sample((o.x, o.y, o.z, o.w), (tw.linear.x, tw.linear.y, tw.linear.z),
                                  (tw.angular.x, tw.angular.y, tw.angular.z),
                                  getattr(msg, 'child_frame_id', ''), limits,
                                  _stamp_seconds(msg), now_s)


def odometry_fields_sample(orientation: Sequence[float], linear: Sequence[float],
                           angular: Sequence[float], child_frame_id: str,
                           limits: VehicleLimits = DEFAULT_VEHICLE_LIMITS,
                           stamp_s: float | None = None,
                           now_s: float | None = None) -> OdometrySample:
    """OdometrySample of an Odometry's fields (pose.pose.orientation x, y, z, w; twist.twist
    linear and angular; child_frame_id; the stamp, s), checked as `odometry_sample` says."""
    sample = OdometrySample(_quaternion(orientation), _vector3(linear), _vector3(angular),
                            child_frame_id)
    _check_finite('Odometry', sample, {'orientation': 'pose.pose.orientation',
                                       'linear': 'twist.twist.linear',
                                       'angular': 'twist.twist.angular'})
    _check_limit('Odometry.twist.twist.linear', sample.linear, limits.max_speed,
                 'max_vehicle_speed', 'm/s')
    _check_limit('Odometry.twist.twist.angular', sample.angular, limits.max_angular_speed,
                 'max_vehicle_angular_speed', 'rad/s')
    _check_stamp('Odometry', stamp_s, now_s)
    return replace(sample, orientation=_unit('Odometry.pose.pose.orientation',
                                             sample.orientation))


def _check_finite(kind: str, sample: ImuSample | OdometrySample,
                  fields: Mapping[str, str] | None = None) -> None:
    for name, values in vars(sample).items():
        if isinstance(values, tuple) and not all(math.isfinite(v) for v in values):
            field_name = (fields or {}).get(name, name)
            raise VehicleInputError(f'{kind}.{field_name}: NaN or infinite values')


def _check_limit(field_name: str, vector: Vector3, limit: float, parameter: str,
                 unit: str) -> None:
    magnitude = math.hypot(*vector)
    if magnitude > limit:
        raise VehicleInputError(f'{field_name}: magnitude {magnitude:.6g} {unit} is beyond '
                                f'{parameter} ({limit:g} {unit})')


def _check_stamp(kind: str, stamp_s: float | None, now_s: float | None) -> None:
    if now_s is None or stamp_s is None:
        return
    ahead = stamp_s - now_s
    if ahead > FUTURE_TOLERANCE_S:
        raise VehicleInputError(f'{kind}.header.stamp: {ahead:.6g} s after the clock of this '
                                f'receiver (more than {FUTURE_TOLERANCE_S:g} s ahead: are the '
                                'clocks apart?)')


def _unit(field_name: str, quaternion: Quaternion) -> Quaternion:
    try:
        return normalised_quaternion(*quaternion)
    except ValueError as exc:
        raise VehicleInputError(f'{field_name}: {exc}') from None


class Mounts:
    """Where each sensor frame sits on the arm's base: a configured `Mount` per input ('imu',
    'odometry'; None: not configured), else the description's frame of that name rigidly
    attached to the base (a URDF with the vehicle in it), else — for an empty frame_id or the
    base frame itself — the identity. `mount(kind, frame_id)` is the Mount or None when the
    frame is unknown; `problem(kind, frame_id)` says why."""

    def __init__(self, arm: Arm, imu: Mount | None = None, odometry: Mount | None = None) -> None:
        self.arm = arm
        self.configured: dict[str, Mount | None] = {'imu': imu, 'odometry': odometry}
        self._cache: dict[str, Mount | None] = {}

    def mount(self, kind: str, frame_id: str) -> Mount | None:
        if self.configured[kind] is not None:
            return self.configured[kind]
        key = frame_id.lstrip('/')
        if key not in self._cache:
            pose = self.arm.fixed_frame(key) if key else np.eye(4)
            self._cache[key] = None if pose is None else Mount.from_pose(np.linalg.inv(pose))
        return self._cache[key]

    def problem(self, kind: str, frame_id: str) -> str:
        return (f'{kind} frame {frame_id!r} is not a frame fixed to the arm base '
                f'{self.arm.base_frame!r} in {self.arm.source}: set {kind}_mount (xyz, rpy of '
                f'the base in that frame)')


class VehicleTimeline:
    """VehicleMotion fed in stamp order without looking ahead: samples (IMU, odometry) wait
    until a state is asked for at a stamp at least theirs, then are applied in stamp order,
    each through its frame's mount (`mounts`: a Mounts; None: the motion's own mounts). The
    live node and the bag tools feed it the same way, so they see the same vehicle. Samples
    from a frame with no known mount are dropped: `rejected` counts them per input, `problem`
    is the last reason."""

    def __init__(self, motion: VehicleMotion, mounts: Mounts | None = None) -> None:
        self.motion, self.mounts = motion, mounts
        self._pending: list[tuple[float, int, ImuSample | OdometrySample]] = []
        self._order = 0
        self.rejected: dict[Sensor, int] = {'imu': 0, 'odometry': 0}
        self.problem = ''

    def add(self, stamp: float, sample: ImuSample | OdometrySample) -> None:
        """An ImuSample or OdometrySample stamped `stamp` (s)."""
        self._pending.append((stamp, self._order, sample))
        self._order += 1

    def state(self, stamp: float) -> VehicleState:
        """The VehicleState at `stamp` from the samples stamped up to it."""
        if self._pending:
            self._pending.sort(key=lambda item: item[:2])
            due = 0
            while due < len(self._pending) and self._pending[due][0] <= stamp:
                self._apply(*self._pending[due][::2])
                due += 1
            del self._pending[:due]
        return self.motion.state(stamp)

    def _apply(self, stamp: float, sample: ImuSample | OdometrySample) -> None:
        kind: Sensor = 'imu' if isinstance(sample, ImuSample) else 'odometry'
        if self.mounts is not None:
            mount = self.mounts.mount(kind, sample.frame_id)
            if mount is None:
                self.rejected[kind] += 1
                self.problem = self.mounts.problem(kind, sample.frame_id)
                return
            setattr(self.motion, f'{kind}_mount', mount)
        if isinstance(sample, ImuSample):
            self.motion.update_imu(stamp, sample.orientation, sample.angular_velocity,
                                   sample.linear_acceleration)
        else:
            self.motion.update_odometry(stamp, sample.orientation, sample.linear, sample.angular)
