# Hydrodynamics of the Reach Bravo 7 (6 revolute joints, no end effector) for the URDF beside it,
# config/urdf/bravo7.urdf: Gepetto/example-robot-data @ 39aa9437,
# robots/bravo7_description/urdf/bravo7_no_ee.urdf, unmodified, BSD-3-Clause
# (LICENSE.bravo7.BSD-3-Clause.txt beside it). Written by hand for this repository.
#
# Sources, cited where used below:
# [DS]  Reach Robotics, "Reach Bravo Kinematic and Dynamic Properties V2.0", Nov 2022 (the
#       datasheet published beside Reach's open-source `reach` ROS 2 driver): per frame the mass
#       (kg), volume (L) and D-H geometry; gear ratio 120 on joints 1-6, torque constants 0.222 /
#       0.215 / 0.209 N m/A (RMS) for the three motor sizes; no rated torque.
# [URDF] the description beside this file: link frames, joint axes, and the <inertial> COMs and
#       inertias (several of which are copies of the Reach Alpha 5's: kinematics real, inertials
#       doubtful).
# [ROV] config/arms/rov_arm_6dof.yaml: this repository's choice of continuous motor currents.
# [SIM] cylinder drag coefficients of 0.6-1.2 are usual for link-like bodies in underwater
#       simulators; strip-theory added mass of a circular cylinder is rho pi r^2 per metre across
#       it (Ca = 1, potential flow), none along it.
#
# Datasheet frame k is the body moved by joint k: frame 0 (the fixed base) = link1, frames 1-6 =
# link2-link7 (checked: frame 2, the 290.8 mm upper arm with the largest volume, 1.96 L, is
# link3, the URDF's 290.55 mm segment from joint2 to joint3; frames 3 + 4 give the forearm's
# 160.26 mm, the URDF's 96.95 + 63.0 mm from joint3 to joint5). Frame 7, the jaw (0.64 kg,
# 0.16 L), is not in this description (no end effector): left out.
#
# What is taken as given [DS]: every link's mass (`mass` scales the URDF's <inertial>: its
# inertia about its COM scaled alike) and its volume. Total 8.46 kg and 4.65 L on the moving
# links (10.95 kg and 5.62 L with the base and the jaw: the sums of the datasheet rows).
# ESTIMATED, from what:
# - COMs and inertia directions: the URDF's (a hydrodynamics file has no key for them; [DS]
#   gives COMs and inertias in its own D-H frames, whose axes were not reconciled with the URDF's
#   frames). link7's URDF COM lies 98 mm behind the wrist joint, inside link6: the Alpha 5's
#   wrist COM copied, implausible; it shifts the gravity torque, not the inertia much.
# - Centres of buoyancy: [DS] gives none for the Bravo. Each is the centre of the link's
#   estimated cylinder below (the volume centroid of the shape the drag uses).
# - Drag and added-mass cylinders: [DS] gives no diameters and the URDF's collision shapes are
#   meshes that are not published with it (`uwarm-manip hydro-from-urdf --from-geometry
#   config/urdf/bravo7.urdf` finds no volume and no cylinder in them). So each link is one
#   cylinder along the segment between its joint axes (URDF origins), of the radius that makes
#   its volume the datasheet's: r = sqrt(V / (pi L)). link7's segment runs from the wrist joint
#   to the tool flange, [DS] frame 6, about 75.5 mm out (its d6 of 224.16 mm less the URDF's
#   148.63 mm from joint5 to joint6). The radii come out 28-54 mm (a Bravo 7 actuator housing is
#   of that order). Cd 1.0 [SIM]; strip added mass, Ca 1.0 [SIM].
# - Effort limits: [DS] publishes none and the URDF's 9.0 N m on joint2, joint3, joint5 is the
#   Alpha 5's SDK value (joint1, joint4, joint6 have no <limit>). As [DS] suggests: torque
#   constant x gear ratio x a continuous current, the currents being [ROV]'s assumption:
#   0.222 N m/A x 120 x 2.25 A = 60 N m on joints 1-3, 0.209 N m/A x 120 x 0.6 A = 15 N m on
#   joints 4-6.
# - The URDF's force_torque_sensor link (no <inertial>, a collision cylinder) and its
#   end_effector_ball (a mesh) are not the datasheet's arm ([DS] frame 6: "wrist, no F/T
#   sensor"): they displace nothing here.
# - Armature: [DS] gives no rotor inertia, so none (0): behind a 120:1 gear the rotors would
#   add J_rotor x 120^2 to each joint. Without it the wrist roll (joint6) turns link7's own
#   ~0.001 kg m^2 with 15 N m: the ellipsoids' longest semi-axis (~1.5e4 rad/s^2) is that, an
#   upper bound; the guaranteed figures are set by the weakest direction and stay plausible.
# Tool point: the URDF's contact_point, 210 mm beyond the wrist joint along link7's z: about
# where the datasheet's jaw tip would be (75.5 mm to the flange + the jaw's 120 mm).
# JointState names: the Reach driver publishes bravo_axis_g (base) ... bravo_axis_b (wrist); add
# `joint_names: {bravo_axis_g: joint1, ..., bravo_axis_b: joint6}` once the driver's signs and
# zeros are checked against this URDF's (not done here).
#
# Task: the full pose, x, y, z of the tool point and rx, ry, rz of link7 (docs/model.md
# section 8). For the position alone, copy this file with `task_space: [x, y, z]`.
arm:
  name: bravo7
  task_space: [x, y, z, rx, ry, rz]
fluid:
  density: 1025.0                 # kg/m^3, sea water
  current: [0.0, 0.0, 0.0]        # m/s, base frame
chain:
  base_link: link1
  tip_link: contact_point
joints:                           # N m, see "Effort limits" above
  joint1: {effort: 60.0}
  joint2: {effort: 60.0}
  joint3: {effort: 60.0}
  joint4: {effort: 15.0}
  joint5: {effort: 15.0}
  joint6: {effort: 15.0}
defaults:
  added_mass: {strip: {ca: 1.0}}  # [SIM]; for the links with cylinders
links:
  link1:                          # [DS] frame 0, the fixed base (moves nothing: no cylinder)
    mass: 1.85
    volume: 0.81e-3
    cylinders: []
  link2:                          # [DS] frame 1: 1.62 kg, 0.74 L; joint1 -> joint2, L 81.6 mm
    mass: 1.62
    volume: 0.74e-3
    cob: [-0.023, 0.0, -0.0337]
    cylinders:
      - {from: [0.0, 0.0, 0.0], to: [-0.046, 0.0, -0.0674], radius: 0.0537, cd: 1.0}
  link3:                          # [DS] frame 2: 2.12 kg, 1.96 L; the upper arm, L 290.6 mm
    mass: 2.12
    volume: 1.96e-3
    cob: [-0.0026, 0.0, -0.145275]
    cylinders:
      - {from: [0.0, 0.0, 0.0], to: [-0.0052, 0.0, -0.29055], radius: 0.0463, cd: 1.0}
  link4:                          # [DS] frame 3: 1.33 kg, 0.44 L; the elbow, L 105.2 mm
    mass: 1.33
    volume: 0.44e-3
    cob: [0.0204, 0.0, 0.048475]
    cylinders:
      - {from: [0.0, 0.0, 0.0], to: [0.0408, 0.0, 0.09695], radius: 0.0365, cd: 1.0}
  link5:                          # [DS] frame 4: 1.33 kg, 0.59 L; the forearm, L 75.1 mm
    mass: 1.33
    volume: 0.59e-3
    cob: [-0.0204, 0.0, -0.0315]
    cylinders:
      - {from: [0.0, 0.0, 0.0], to: [-0.0408, 0.0, -0.063], radius: 0.0500, cd: 1.0}
  link6:                          # [DS] frame 5: 0.97 kg, 0.39 L; the wrist, L 154.1 mm
    mass: 0.97
    volume: 0.39e-3
    cob: [-0.0204, 0.0, -0.074315]
    cylinders:
      - {from: [0.0, 0.0, 0.0], to: [-0.0408, 0.0, -0.14863], radius: 0.0284, cd: 1.0}
  link7:                          # [DS] frame 6: 1.09 kg, 0.53 L; wrist joint -> flange, 75.5 mm
    mass: 1.09
    volume: 0.53e-3
    cob: [0.0, 0.0, 0.03775]
    cylinders:
      - {from: [0.0, 0.0, 0.0], to: [0.0, 0.0, 0.0755], radius: 0.0473, cd: 1.0}
  force_torque_sensor:            # not on the datasheet's arm (see above)
    volume: 0.0
    cylinders: []
  end_effector_ball:              # the description's contact sphere, not the datasheet's arm
    volume: 0.0
    cylinders: []
