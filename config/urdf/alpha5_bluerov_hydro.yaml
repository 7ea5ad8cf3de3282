# Hydrodynamics of the Reach Alpha 5 on a BlueROV2 heavy, for config/urdf/alpha5_bluerov.urdf
# (H. Kolano's published URDF, unmodified, MIT: LICENSE.alpha5_bluerov.MIT.txt beside it).
#
# Source of every number below unless a comment says otherwise: the system identification of
# the same arm in the same repository, github.com/hkolano/UVMS-SysID-with-EAs @ 18d9b2f5,
# src/julia-sim/ConfigFiles/MagicNumAlpha.jl and ConstMagicNums.jl (MIT), in the URDF's link
# frames: actual link masses, displaced volumes, centres of buoyancy and a per-axis quadratic
# drag law F = -c o |v| o v at the centre of buoyancy. The recording this arm replays
# (bags/alpha5_hinsdale2023_traj003.mcap) was made in the Hinsdale wave basin: fresh water,
# 997 kg/m^3 (the rho of MagicNumAlpha.jl).
#
# Masses: the URDF's <inertial> masses are "actual + added mass" (its own comments say so).
# Each moving link's `mass` puts the actual mass back (the <inertial> scaled: same COM, inertia
# scaled alike), so gravity uses the actual mass, and `added_mass: {ratio: (URDF - actual) /
# actual}` returns the rest as added mass, so that rigid + added inertia is the URDF's inertia
# exactly (the inertia the identified model used).
#
# Drag: for each link three orthogonal cylinders through the centre of buoyancy, radius 0.02 m
# (the arm's 40 mm tubes), whose cross-flow drag matches the identified law along each link axis:
# a cylinder along axis i resists flow across it with k_i = rho Cd r l, so c_x = k_y + k_z etc.
# and k_i = (c_j + c_k - c_i) / 2; Cd_i = k_i / (rho r l_i) is written out below. Exact for flow
# along a link axis; between axes cross-flow drag and the per-axis law differ slightly.
#
# Efforts: Reach Robotics' Alpha 5 SDK URDF gives 9.0 N m on axes b-e (REAL_ARMS figures from
# the Reach "Alpha MKII Kinematic and Dynamic Properties" datasheet set); the hkolano URDF has
# 9.0 on r5m_joint5..3 but 5.0 on r5m_joint2 (axis b), so every limit is given here with its
# source.
arm:
  name: alpha5_bluerov
  gravity: [0.0, 0.0, -9.81]      # m/s^2 in vehicle_frame (z up, the URDF's world convention)
fluid:
  density: 997.0                  # kg/m^3, fresh water of the Hinsdale basin (MagicNumAlpha.jl)
chain:
  base_link: vehicle_frame        # the BlueROV frame: the arm base is fixed to it (arm_to_vehicle)
  tip_link: r5m_jaw               # the jaw frame, 0.19 m along the wrist's -z
joint_names:                      # the Reach driver's JointState names in the recording
  axis_e: r5m_joint5              # base rotation
  axis_d: r5m_joint4              # shoulder
  axis_c: r5m_joint3              # elbow
  axis_b: r5m_joint2              # wrist rotation (axis_a, the jaw, is fixed in this URDF)
joints:
  r5m_joint5: {effort: 9.0}       # N m, Reach Alpha 5 SDK URDF (axes b-e); the URDF agrees
  r5m_joint4: {effort: 9.0}       # N m, same source; the URDF agrees
  r5m_joint3: {effort: 9.0}       # N m, same source; the URDF agrees
  r5m_joint2: {effort: 9.0}       # N m, same source; the hkolano URDF says 5.0
links:
  r5m_shoulder_link:
    mass: 0.194                   # kg actual (URDF 0.226 = actual + added)
    added_mass: {ratio: (0.226 - 0.194) / 0.194}
    volume: 0.018e-3              # m^3 (0.018 L)
    cob: [-0.001, -0.003, 0.032]  # m
    cylinders:                    # c = (0.26, 0.26, 0.30) N s^2/m^2 -> k = (0.15, 0.15, 0.11)
      - {from: [-0.021, -0.003, 0.032], to: [0.019, -0.003, 0.032], radius: 0.02, cd: 0.15 / (997 * 0.02 * 0.04)}
      - {from: [-0.001, -0.023, 0.032], to: [-0.001, 0.017, 0.032], radius: 0.02, cd: 0.15 / (997 * 0.02 * 0.04)}
      - {from: [-0.001, -0.003, -0.001], to: [-0.001, -0.003, 0.065], radius: 0.02, cd: 0.11 / (997 * 0.02 * 0.066)}
  r5m_upper_arm_link:
    mass: 0.429                   # kg actual (URDF 0.630)
    added_mass: {ratio: (0.630 - 0.429) / 0.429}
    volume: 0.203e-3
    cob: [0.073, 0.0, -0.002]
    cylinders:                    # c = (0.3, 1.6, 1.6) -> k = (1.45, 0.15, 0.15): the long tube
      - {from: [-0.002, 0.0, -0.002], to: [0.148, 0.0, -0.002], radius: 0.02, cd: 1.45 / (997 * 0.02 * 0.15)}
      - {from: [0.073, -0.02, -0.002], to: [0.073, 0.02, -0.002], radius: 0.02, cd: 0.15 / (997 * 0.02 * 0.04)}
      - {from: [0.073, 0.0, -0.022], to: [0.073, 0.0, 0.018], radius: 0.02, cd: 0.15 / (997 * 0.02 * 0.04)}
  r5m_forearm_link:
    mass: 0.115                   # kg actual (URDF 0.147)
    added_mass: {ratio: (0.147 - 0.115) / 0.115}
    volume: 0.025e-3
    cob: [0.003, 0.001, -0.017]
    cylinders:                    # c = (0.26, 0.30, 0.26) -> k = (0.15, 0.11, 0.15)
      - {from: [-0.017, 0.001, -0.017], to: [0.023, 0.001, -0.017], radius: 0.02, cd: 0.15 / (997 * 0.02 * 0.04)}
      - {from: [0.003, -0.019, -0.017], to: [0.003, 0.021, -0.017], radius: 0.02, cd: 0.11 / (997 * 0.02 * 0.04)}
      - {from: [0.003, 0.001, -0.037], to: [0.003, 0.001, 0.003], radius: 0.02, cd: 0.15 / (997 * 0.02 * 0.04)}
  r5m_wrist_link:
    mass: 0.333                   # kg actual (URDF 0.559)
    added_mass: {ratio: (0.559 - 0.333) / 0.333}
    volume: 0.155e-3
    cob: [0.0, 0.0, -0.098]
    cylinders:                    # c = (1.8, 1.8, 0.3) -> k = (0.15, 0.15, 1.65): the long tube
      - {from: [-0.02, 0.0, -0.098], to: [0.02, 0.0, -0.098], radius: 0.02, cd: 0.15 / (997 * 0.02 * 0.04)}
      - {from: [0.0, -0.02, -0.098], to: [0.0, 0.02, -0.098], radius: 0.02, cd: 0.15 / (997 * 0.02 * 0.04)}
      - {from: [0.0, 0.0, -0.168], to: [0.0, 0.0, -0.028], radius: 0.02, cd: 1.65 / (997 * 0.02 * 0.14)}
  # The jaw: fixed to the wrist in this URDF (three links folded into the wrist). MagicNumAlpha.jl
  # gives the jaw a volume of 0.02 L ("reasonable estimate"), its centre of buoyancy at the jaw
  # frame and drag 0.05 on each axis; all of it is put on r5m_jaw. Masses are the URDF's: 0.01 kg
  # r5m_jaw and 0.05 kg per finger ("TODO: get appropriate masses (this is 50g ball at end)"),
  # 0.11 kg in all where MagicNumAlpha.jl weighs the jaw at 0.05 kg; the URDF's is what the
  # identified model's inertia used, and no actual/added split is known for them.
  r5m_jaw:
    volume: 0.02e-3
    cob: [0.0, 0.0, 0.0]
    added_mass: {ratio: 0.0}
    cylinders:                    # c = (0.05, 0.05, 0.05) -> k = 0.025 on each axis
      - {from: [-0.02, 0.0, 0.0], to: [0.02, 0.0, 0.0], radius: 0.02, cd: 0.025 / (997 * 0.02 * 0.04)}
      - {from: [0.0, -0.02, 0.0], to: [0.0, 0.02, 0.0], radius: 0.02, cd: 0.025 / (997 * 0.02 * 0.04)}
      - {from: [0.0, 0.0, -0.02], to: [0.0, 0.0, 0.02], radius: 0.02, cd: 0.025 / (997 * 0.02 * 0.04)}
  r5m_jaw1:                       # a finger: its buoyancy and drag are in r5m_jaw's
    volume: 0.0
    added_mass: {ratio: 0.0}
    cylinders: []
  r5m_jaw2:
    volume: 0.0
    added_mass: {ratio: 0.0}
    cylinders: []
