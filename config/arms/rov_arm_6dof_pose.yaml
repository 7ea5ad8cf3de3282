# The 6-joint ROV arm of rov_arm_6dof.yaml (identical below the arm section) with the full
# pose as its task space: the tool point's linear rows x, y, z (m/s^2) and the last link's
# angular rows rx, ry, rz (rad/s^2), docs/model.md section 8. Its capability figures say how
# hard the tool can accelerate while it keeps its orientation, and turn while its point holds
# still (guaranteed_acceleration, guaranteed_angular_acceleration).
#
# A realistic 6-joint electric ROV arm: anthropomorphic (yaw - pitch - pitch) with a spherical
# wrist, about 1.0 m reach from the shoulder, 9.5 kg in air, 5.2 L displaced volume.
# It is not a copy of a product: its proportions, masses and volumes follow the published Reach
# Bravo 7 figures (Reach Robotics, "Reach Bravo Kinematic and Dynamic Properties V2.0", Nov 2022:
# 1.0-2.1 kg and 0.4-2.0 L per link, ~11 kg and ~5.6 L in all), simplified to aluminium-tube
# links that can be drawn and checked by hand.
#
# Frames: standard D-H (Fu, Gonzalez & Lee); base frame REP 103 (x forward, y left, z up).
# Zero pose, checked by drawing: the arm stands out straight along +x at shoulder height
# (0.15 m), elbow offset 0.05 m up; tool point at x = 0.05 + 0.42 + 0.35 + 0.12 + 0.08 = 1.02 m,
# z = 0.15 + 0.05 = 0.20 m. Reach from the shoulder axis: 1.02 m.
#
# Effort limits: as the Bravo datasheet suggests (no rated torque published), motor torque
# constant x gear ratio x a stated continuous current: 0.222 N m/A x 120 x 2.25 A = 60 N m on the
# large joints 1-3, 0.209 N m/A x 120 x 0.6 A = 15 N m on the wrist joints 4-6.
# Link properties: uniform tubes, inertia about the COM m(3r^2 + L^2)/12 across and m r^2/2
# along the tube, plus housings; volume = tube volume rounded up for housings.
# Hydrodynamics: cylinder Cd 1.0-1.2 (0.6-1.2 is usual for link-like bodies in simulators),
# strip-theory added mass (Ca = 1, rho pi r^2 per metre across each cylinder).
arm:
  name: rov_arm_6dof_pose
  base_frame: arm_base_link
  gravity: [0.0, 0.0, -9.81]
  task_space: [x, y, z, rx, ry, rz]
  tool: [0.0, 0.0, 0.08]          # jaw tip, 80 mm beyond the wrist flange along z6
fluid:
  density: 1025.0                 # kg/m^3, sea water
  current: [0.0, 0.0, 0.0]        # m/s, base frame; the node can override it live
joints:
  - name: shoulder_yaw_joint      # turret about the base z axis
    type: revolute
    dh: {d: 0.15, a: 0.05, alpha: pi/2, theta: 0.0}
    effort_limit: 60.0
    link:                         # turret column, base plate to shoulder axis (along y1)
      mass: 2.0
      com: [-0.04, -0.07, 0.0]
      inertia: [0.0048, 0.0, 0.0, 0.0020, 0.0, 0.0048]   # r 0.045, L 0.15 along y1
      volume: 1.0e-3
      cob: [-0.05, -0.075, 0.0]
      cylinders:
        - {from: [-0.05, -0.15, 0.0], to: [-0.05, 0.0, 0.0], radius: 0.045, cd: 1.0}
      added_mass: {strip: {ca: 1.0}}
  - name: shoulder_pitch_joint
    type: revolute
    dh: {a: 0.42, alpha: 0.0, d: 0.0, theta: 0.0}
    effort_limit: 60.0
    link:                         # upper arm tube, shoulder to elbow along -x2
      mass: 2.4
      com: [-0.20, 0.0, 0.0]      # a little toward the elbow motor
      inertia: [0.00164, 0.0, 0.0, 0.0361, 0.0, 0.0361]  # r 0.037, L 0.42 along x2
      volume: 1.8e-3              # pi 0.037^2 0.42 = 1.81 L
      cob: [-0.21, 0.0, 0.0]
      cylinders:
        - {from: [-0.42, 0.0, 0.0], to: [0.0, 0.0, 0.0], radius: 0.037, cd: 1.1}
      added_mass: {strip: {ca: 1.0}}
  - name: elbow_pitch_joint       # theta offset pi/2: forearm in line with the upper arm at q=0
    type: revolute
    dh: {a: 0.05, alpha: pi/2, d: 0.0, theta: pi/2}
    effort_limit: 60.0
    link:                         # elbow housing, start of the forearm along z3
      mass: 1.3
      com: [0.0, 0.0, 0.04]
      inertia: [0.0012, 0.0, 0.0, 0.0012, 0.0, 0.0010]   # r 0.04, L 0.08 along z3
      volume: 0.45e-3
      cob: [0.0, 0.0, 0.04]
      cylinders:
        - {from: [0.0, 0.0, 0.0], to: [0.0, 0.0, 0.08], radius: 0.04, cd: 1.0}
      added_mass: {strip: {ca: 1.0}}
  - name: forearm_roll_joint
    type: revolute
    dh: {d: 0.35, a: 0.0, alpha: -pi/2, theta: 0.0}
    effort_limit: 15.0
    link:                         # forearm tube, 0.27 m toward the wrist centre along -y4
      mass: 1.7
      com: [0.0, 0.14, 0.0]
      inertia: [0.01085, 0.0, 0.0, 0.00104, 0.0, 0.01085] # r 0.035, L 0.27 along y4
      volume: 1.04e-3             # pi 0.035^2 0.27 = 1.04 L
      cob: [0.0, 0.135, 0.0]
      cylinders:
        - {from: [0.0, 0.27, 0.0], to: [0.0, 0.0, 0.0], radius: 0.035, cd: 1.1}
      added_mass: {strip: {ca: 1.0}}
  - name: wrist_pitch_joint
    type: revolute
    dh: {a: 0.0, alpha: pi/2, d: 0.0, theta: 0.0}
    effort_limit: 15.0
    link:                         # wrist housing around the wrist centre, along z5
      mass: 1.0
      com: [0.0, 0.0, 0.035]
      inertia: [0.0010, 0.0, 0.0, 0.0010, 0.0, 0.0008]
      volume: 0.40e-3
      cob: [0.0, 0.0, 0.035]
      cylinders:
        - {from: [0.0, 0.0, 0.0], to: [0.0, 0.0, 0.07], radius: 0.038, cd: 1.0}
      added_mass: {strip: {ca: 1.0}}
  - name: wrist_roll_joint
    type: revolute
    dh: {d: 0.12, a: 0.0, alpha: 0.0, theta: 0.0}
    effort_limit: 15.0
    link:                         # wrist roll motor and jaws, z6 from -0.05 to the jaw tip
      mass: 1.1
      com: [0.0, 0.0, 0.02]
      inertia: [0.00189, 0.0, 0.0, 0.00189, 0.0, 0.00067] # r 0.035, L 0.13 along z6
      volume: 0.50e-3
      cob: [0.0, 0.0, 0.02]
      cylinders:
        - {from: [0.0, 0.0, -0.05], to: [0.0, 0.0, 0.08], radius: 0.035, cd: 1.2}  # bluff jaws
      added_mass: {strip: {ca: 1.0}}
