"""The real descriptions against an independent model of the same files: Pinocchio's
`buildModelFromUrdf` (urdfdom's parse) with every joint off the chain locked by
`buildReducedModel` at the value the arm folded it at. Air M, C(q, qd) qd + G and the tool's
translational Jacobian agree to 1e-12; water M - air M equals the sum of the links' added
masses over Pinocchio's body Jacobians of their frames, and G_water - G_air the buoyancy over
the Jacobians of their centres of buoyancy. Joint armature and friction against a hand
computation of the documented contract (skipped until the evaluation core reports F)."""
import copy
from dataclasses import replace

import numpy as np
import pytest
from test_real_arms import ALPHA5, ALPHA5_HYDRO, BRAVO7, BRAVO_HYDRO, DAVE, OBERON7, OBERON7_HYDRO

from uwarm_manip import evaluate
from uwarm_manip.description.hydro_file import hydrodynamics_from_dict, load_hydrodynamics
from uwarm_manip.description.hydro_from_urdf import hydro_from_urdf
from uwarm_manip.description.urdf import arm_from_urdf
from uwarm_manip.description.urdf_reader import read_urdf

pin = pytest.importorskip('pinocchio')
TOL = 1e-12


def _quiet(line):
    pass


@pytest.fixture(scope='module')
def arms(tmp_path_factory):
    """name -> (URDF path, Robot, Hydrodynamics, Arm)."""
    dave_hydro = tmp_path_factory.mktemp('dave') / 'dave_hydro.yaml'
    dave_hydro.write_text(hydro_from_urdf(DAVE, warn=_quiet))
    cases = {'alpha5': (ALPHA5, load_hydrodynamics(ALPHA5_HYDRO), {}),
             'oberon7': (OBERON7, load_hydrodynamics(OBERON7_HYDRO), {}),
             'dave_oberon7': (DAVE, load_hydrodynamics(str(dave_hydro)),
                              dict(base_link='oberon7/base', tip_link='oberon7/end_effector')),
             'bravo7': (BRAVO7, hydrodynamics_from_dict(copy.deepcopy(BRAVO_HYDRO), 'b.yaml',
                                                        default_name='bravo7'), {})}
    out = {}
    for name, (path, hydro, chain) in cases.items():
        robot = read_urdf(path, warn=_quiet)
        out[name] = (path, robot, hydro, arm_from_urdf(robot, hydro, warn=_quiet, **chain))
    return out


def _set(model, q, joint_id, value):
    """Joint `joint_id` of a Pinocchio model at `value` (rad | m) in configuration q."""
    joint = model.joints[joint_id]
    if joint.nq == 2:                                   # continuous: (cos, sin)
        q[joint.idx_q:joint.idx_q + 2] = np.cos(value), np.sin(value)
    else:
        q[joint.idx_q] = value


class PinocchioArm:
    """The reduced Pinocchio model of `arm`'s chain (locked joints at the arm's values)."""

    def __init__(self, path, robot, arm):
        full = pin.buildModelFromUrdf(path)
        reference = pin.neutral(full)
        lock = []
        for joint_id in range(1, full.njoints):
            name = full.names[joint_id]
            if name in arm.joint_names:
                continue
            lock.append(joint_id)
            joint = robot.joints[name]
            value = arm.locked_values.get(name, joint.lower if joint.type == 'fixed'
                                          else joint.clamp(0.0))
            _set(full, reference, joint_id, value)
        self.model = pin.buildReducedModel(full, lock, reference)
        self.data = self.model.createData()
        assert tuple(self.model.names[1:]) == arm.joint_names
        self.arm = arm
        self.base = self.model.getFrameId(arm.base_frame)
        self.tip = self.model.getFrameId(robot.joints[arm.joint_names[-1]].child)
        self.tip_link = self.model.frames[self.tip].name

    def q(self, q):
        out = pin.neutral(self.model)
        for k, value in enumerate(q):
            _set(self.model, out, k + 1, value)
        return out

    def update(self, q):
        pin.framesForwardKinematics(self.model, self.data, q)
        pin.computeJointJacobians(self.model, self.data, q)
        rotation = self.data.oMf[self.base].rotation
        self.model.gravity.linear = rotation @ self.arm.gravity
        return rotation

    def tip_angular(self, q, qd):
        """(rotation, J_w, alpha) at joint positions q and velocities qd (the arm's): the base
        frame's rotation in the world, and the tip link's angular Jacobian (3, n) and angular
        acceleration at qdd = 0 (3,), both on world axes (LOCAL_WORLD_ALIGNED). Leaves the
        data at that state, as `update` does, for `point_jacobian`."""
        pq = self.q(q)
        rotation = self.update(pq)
        angular = pin.getFrameJacobian(self.model, self.data, self.tip,
                                       pin.LOCAL_WORLD_ALIGNED)[3:].copy()
        pin.forwardKinematics(self.model, self.data, pq, qd, np.zeros(len(qd)))
        pin.updateFramePlacements(self.model, self.data)
        alpha = pin.getFrameAcceleration(self.model, self.data, self.tip,
                                         pin.LOCAL_WORLD_ALIGNED).angular
        return rotation, angular, alpha

    def point_jacobian(self, frame, point):
        """(3, n) world-axes Jacobian of `point` (frame coordinates) of a frame."""
        j = pin.getFrameJacobian(self.model, self.data, frame, pin.LOCAL_WORLD_ALIGNED)
        r = self.data.oMf[frame].rotation @ point
        skew = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        return j[:3] - skew @ j[3:]


def states(arm, count=8, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, (count, arm.dof)), rng.uniform(-1.0, 1.0, (count, arm.dof))


def close(ours, theirs, what):
    scale = max(np.abs(theirs).max(), 1e-300)
    error = np.abs(np.asarray(ours) - theirs).max() / scale
    assert error <= TOL, f'{what}: relative error {error:.2e}'
    return error


NAMES = ['alpha5', 'oberon7', 'dave_oberon7', 'bravo7']


def urdf_masses(robot, hydro, arm):
    """`arm` with the URDF's own <inertial> masses (the hydrodynamics entries' `mass` dropped):
    the rigid bodies Pinocchio reads."""
    links = {name: replace(entry, mass=None) for name, entry in hydro.links.items()}
    return arm_from_urdf(robot, replace(hydro, links=links), warn=_quiet)


@pytest.mark.parametrize('name', NAMES)
def test_air_model_matches_pinocchio(arms, name):
    path, robot, hydro, arm = arms[name]
    arm = urdf_masses(robot, hydro, arm) if any(
        e.mass is not None for e in hydro.links.values()) else arm
    model = PinocchioArm(path, robot, arm)
    # the tool point: the tip link's origin + arm.tool, expressed in the tip link's frame
    tip_joint = arm.joints[-1]
    tool_in_tip = tip_joint.joint_to_link[:3, :3].T @ (arm.tool - tip_joint.joint_to_link[:3, 3])
    tip_frame = model.model.getFrameId(robot.joints[arm.joint_names[-1]].child)
    for q, qd in zip(*states(arm)):
        result = evaluate(arm, q, qd).media['air']
        pq = model.q(q)
        rotation = model.update(pq)
        mass = pin.crba(model.model, model.data, pq)
        mass = np.triu(mass) + np.triu(mass, 1).T
        close(result.M, mass, f'{name} M')
        close(result.C + result.G, pin.rnea(model.model, model.data, pq, qd, np.zeros(arm.dof)),
              f'{name} C qd + G')
        jacobian = rotation.T @ model.point_jacobian(tip_frame, tool_in_tip)
        close(evaluate(arm, q, qd).J, jacobian, f'{name} J')


def added_and_buoyancy(model, robot, hydro, arm):
    """(water M - air M, G_water - G_air) summed link by link over Pinocchio's frames."""
    delta_m, delta_g = np.zeros((arm.dof, arm.dof)), np.zeros(arm.dof)
    g = model.model.gravity.linear
    for frame_id, frame in enumerate(model.model.frames):
        if frame.type != pin.FrameType.BODY or frame.parentJoint == 0:
            continue
        entry, link = hydro.links.get(frame.name), robot.links[frame.name]
        if entry is None:
            continue
        inertial = link.inertial
        rigid = np.zeros((6, 6)) if inertial is None else pin.Inertia(
            inertial.mass, inertial.com, inertial.inertia).matrix()
        if entry.mass is not None:
            rigid = rigid * (entry.mass / inertial.mass)
        spec = entry.added_mass or {'ratio': 0.0}
        (kind, value), = spec.items()
        added = (np.array(value, dtype=float) if kind == 'matrix'
                 else hydro.reader.number(value, 'ratio') * rigid)
        body = pin.getFrameJacobian(model.model, model.data, frame_id, pin.LOCAL)
        delta_m += body.T @ added @ body
        cob = entry.cob if entry.cob is not None else (inertial.com if inertial is not None
                                                       else np.zeros(3))
        delta_g += hydro.density * entry.volume * model.point_jacobian(frame_id, cob).T @ g
    return delta_m, delta_g


@pytest.mark.parametrize('name', NAMES)
def test_water_minus_air_is_the_sum_over_pinocchio_frames(arms, name):
    path, robot, hydro, arm = arms[name]
    model = PinocchioArm(path, robot, arm)
    for q in states(arm, seed=1)[0]:
        result = evaluate(arm, q, np.zeros(arm.dof))
        water, air = result.media['water'], result.media['air']
        model.update(model.q(q))
        delta_m, delta_g = added_and_buoyancy(model, robot, hydro, arm)
        close(water.M - air.M, delta_m, f'{name} added mass')
        if np.abs(delta_g).max() > 0:
            close(water.G - air.G, delta_g, f'{name} buoyancy')
        assert np.abs(delta_m).max() > 0


JOINTS = {'r5m_joint5': {'armature': 0.02, 'damping': 0.3, 'friction': 0.2},
          'r5m_joint4': {'armature': 0.03, 'friction': 0.5},
          'r5m_joint2': {'damping': 1.1}}


def test_armature_and_joint_friction_by_hand(arms):
    """M gains diag(armature); F = damping qd + friction sign(qd), sign(0) = 0, in both media;
    bias = C + D + G + F."""
    path, robot, hydro, plain = arms['alpha5']
    with_joints = copy.deepcopy(load_hydrodynamics(ALPHA5_HYDRO))
    from uwarm_manip.description.hydro_file import JointProperties
    joints = dict(with_joints.joints)
    for name, values in JOINTS.items():
        joints[name] = JointProperties(name, effort=9.0, **values)
    arm = arm_from_urdf(robot, replace(with_joints, joints=joints), warn=_quiet)
    armature = np.array([0.02, 0.03, 0.0, 0.0])
    damping = np.array([0.3, 0.0, 0.0, 1.1])
    friction = np.array([0.2, 0.5, 0.0, 0.0])
    q = np.array([3.2, 1.0, 1.0, 2.0])
    for qd in (np.array([0.4, -0.2, 0.0, 0.3]), np.zeros(4)):
        result, base = evaluate(arm, q, qd), evaluate(plain, q, qd)
        expected_f = damping * qd + friction * np.sign(qd)
        for medium in ('water', 'air'):
            ours, reference = result.media[medium], base.media[medium]
            np.testing.assert_allclose(ours.M, reference.M + np.diag(armature), rtol=1e-14,
                                       atol=1e-17)
            np.testing.assert_allclose(ours.F, expected_f, rtol=1e-15, atol=0)
            np.testing.assert_allclose(ours.bias, ours.C + ours.D + ours.G + ours.F,
                                       rtol=1e-14, atol=1e-16)
