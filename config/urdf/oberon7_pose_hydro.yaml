# The ECA Oberon 7 with the full pose as its task: oberon7_hydro.yaml (below, unchanged: its
# header and every number) with one key added, arm.task_space: [x, y, z, rx, ry, rz], so that
# the ellipsoids and the capability are over the tool point's position and the end effector's
# orientation (docs/model.md section 8). test/test_real_arms.py checks that this file is
# oberon7_hydro.yaml but for that key. The README's "The tool's orientation" figures:
#   uwarm-manip evaluate --urdf config/urdf/oberon7.urdf --hydro config/urdf/oberon7_pose_hydro.yaml \
#     --q 0,0.5,-1,0,0.5,0 --qd 0,0,0,0,0,0 --current 0,0.5,0 --json
#
# Hydrodynamics of the ECA Oberon 7 (uuv_manipulators' description, config/urdf/oberon7.urdf,
# Apache-2.0, LICENSE.oberon7.Apache-2.0.txt beside it), written by
#   uwarm-manip hydro-from-urdf test/data/uuv/oberon7_with_hydro_model.xacro --package-path test/data/uuv
# from the arm's own underwater_object_plugin parameters (uuv_manipulators
# oberon7_description/urdf/serial_arm.gazebo.xacro, parameters/serial_arm.xacro) and reviewed.
# Regenerate with that command; test/test_real_arms.py checks that the numbers below are what it
# writes.
#
# REVIEW: these are the simulator's numbers, translated faithfully, and several are implausible
# for the real arm (each link says which below):
# - Added mass is several times the link mass (4x the upper arm's 12.4 kg, 8-12x the base,
#   shoulder, elbow, forearm and wrist) and 14-42x the water each link displaces. uuv's cylinder
#   model takes the smallest side of the link's bounding box as the cylinder's *radius* (not half
#   of it), so every link is modelled twice as fat (4x the cross-section), and its axial added
#   mass rho pi r^2 is a per-metre value used as a mass. A slender link's transverse added mass
#   is about the water it displaces (rho V, 1-4 kg here).
# - The volumes come from the bounding boxes scaled to a total of 15.6 L (total_volume) and the
#   centres of buoyancy default to the link origins, i.e. the joint axes: the buoyancy then
#   gives no torque about the joint that carries the link. The COMs would be the better guess.
# - The transverse drag uses r L where the projected area is 2 r L; with r twice too big the
#   two errors cancel, and the drag coefficients follow uuv's length/diameter tables.
# - The joints' <dynamics> (damping 10-300 N m s/rad, friction 5-1000 N m) are simulator tuning
#   and are not used (joint_friction stays file, no joint friction given).
# Use these numbers to compare with the simulator, not as the arm's hydrodynamics.
arm:
  name: oberon7
  task_space: [x, y, z, rx, ry, rz]   # the full pose (the one change from oberon7_hydro.yaml)
chain:                 # added in review: the arm from its base to the gripper (fingers locked)
  base_link: /base
  tip_link: /end_effector
joints:                # added in review: the limits are the URDF's own (uuv simulator values; no
  /azimuth: {effort: 200.0}     # datasheet of the Oberon 7 in this repository): N m
  /shoulder: {effort: 5000.0}
  /elbow: {effort: 300.0}
  /roll: {effort: 1000.0}
  /pitch: {effort: 50.0}
  /wrist: {effort: 10.0}
fluid:
  density: 1028.0   # kg/m^3, from the plugin block (see above)
links:
  /base:
    # from /robot/gazebo[11]/plugin[@name='uuv_plugin']/link[@name='/base']
    volume: 0.002788456953271419   # <volume>, m^3
    cob: [0.0, 0.0, 0.0]   # no <center_of_buoyancy>: uuv applies buoyancy at the link origin
    added_mass:   # uuv cylinder model along x, r = 0.155615 m, L = 0.282087 m, rho 1028: added mass rho pi r^2 L across, rho pi r^2 along, rho pi r^2 L^3/12 for rotation across; drag 1/2 rho Cd r L across (Cd 0.63), 1/2 rho Cd pi r^2 along (Cd 0.91); placed at the link COM (uuv takes the velocity of the link origin and applies the force at the COM: the model needs one place for the body) and moved to the link origin; kg, kg m, kg m^2
      matrix:
        - [78.20704946916501, 0.0, 0.0, 0.0, -0.764943150857903, 0.10722186482222523]
        - [0.0, 22.061191963608348, 0.0, 0.21578051859605324, 0.0, -2.2409979408552996]
        - [0.0, 0.0, 22.061191963608348, -0.030245894182107047, 2.2409979408552996, 0.0]
        - [0.0, 0.21578051859605324, -0.030245894182107047, 0.0021520163733116655, -0.003072408176912616, -0.021919200859505685]
        - [-0.764943150857903, 0.0, 2.2409979408552996, -0.0030724081769126156, 0.38141446206043184, -0.0010487370598261851]
        - [0.10722186482222523, -2.2409979408552996, 0.0, -0.021919200859505685, -0.001048737059826185, 0.374079554278562]
    # drag: quadratic damping [35.58420750847008, 14.214716341289098, 14.214716341289098] N s^2/m^2 (x, y, z; the shape model) at [-0.101581, -0.001371, -0.009781], as cross-flow cylinders through it, as long as the body along each axis [0.282087, 0.31123, 0.31123] m
    cylinders:
      - {from: [-0.101581, -0.15698600000000001, -0.009781], to: [-0.101581, 0.154244, -0.009781], radius: 0.14832925, cd: 0.37490905883146936}
      - {from: [-0.101581, -0.001371, -0.16539600000000002], to: [-0.101581, -0.001371, 0.145834], radius: 0.14832925, cd: 0.37490905883146936}
    # not represented: per-axis drag [35.58420750847008, 14.214716341289098, 14.214716341289098] is not a sum of cross-flow terms; the cylinders give [35.58420750847007, 17.792103754235036, 17.792103754235036]
    # implausible: buoyancy at the link origin, 0.102 m from the COM: an arm link's origin is on its joint axis, so its buoyancy gives no torque about that joint; the COM (or a measured centre) is the better guess
    # implausible: uuv takes the smallest <box> side 0.155615 m as the radius (not half of it): the body is modelled 2x too fat
    # implausible: uuv's axial added mass rho pi r^2 = 78.21 has no length (kg/m taken as kg) and its transverse drag uses r L, not 2 r L
    # implausible: added mass up to 78.21 kg is 8.1x the link's mass (9.675 kg)
    # implausible: added mass up to 78.21 kg is 27x the water the link displaces (2.867 kg); a slender body's transverse added mass is about its displaced water
  /shoulder_link:
    # from /robot/gazebo[11]/plugin[@name='uuv_plugin']/link[@name='/shoulder_link']
    volume: 0.0019375025449559686   # <volume>, m^3
    cob: [0.0, 0.0, 0.0]   # no <center_of_buoyancy>: uuv applies buoyancy at the link origin
    added_mass:   # uuv cylinder model along x, r = 0.136368 m, L = 0.239627 m, rho 1028: added mass rho pi r^2 L across, rho pi r^2 along, rho pi r^2 L^3/12 for rotation across; drag 1/2 rho Cd r L across (Cd 0.63), 1/2 rho Cd pi r^2 along (Cd 0.91); placed at the link COM (uuv takes the velocity of the link origin and applies the force at the COM: the model needs one place for the body) and moved to the link origin; kg, kg m, kg m^2
      matrix:
        - [60.05759397882468, 0.0, 0.0, 0.0, 1.0439811561339094, -0.32677336883878505]
        - [0.0, 14.391421072363821, 0.0, -0.2501660725009003, 0.0, 0.5709076739406728]
        - [0.0, 0.0, 14.391421072363821, 0.07830372205473154, -0.5709076739406728, 0.0]
        - [0.0, -0.2501660725009003, 0.07830372205473154, 0.004774687389982944, -0.0031063086539112003, -0.009924088096110714]
        - [1.0439811561339094, 0.0, -0.5709076739406728, -0.0031063086539112003, 0.10965969986258411, -0.005680301470524601]
        - [-0.32677336883878505, 0.5709076739406728, 0.0, -0.009924088096110714, -0.005680301470524601, 0.0932901493253602]
    # drag: quadratic damping [27.326205260365228, 10.581613392611517, 10.581613392611517] N s^2/m^2 (x, y, z; the shape model) at [0.03967, 0.005441, 0.017383], as cross-flow cylinders through it, as long as the body along each axis [0.239627, 0.272736, 0.272736] m
    cylinders:
      - {from: [0.03967, -0.130927, 0.017383], to: [0.03967, 0.141809, 0.017383], radius: 0.12809075, cd: 0.38044859148309584}
      - {from: [0.03967, 0.005441, -0.118985], to: [0.03967, 0.005441, 0.153751], radius: 0.12809075, cd: 0.38044859148309584}
    # not represented: per-axis drag [27.326205260365228, 10.581613392611517, 10.581613392611517] is not a sum of cross-flow terms; the cylinders give [27.326205260365224, 13.663102630182612, 13.663102630182612]
    # implausible: uuv takes the smallest <box> side 0.136368 m as the radius (not half of it): the body is modelled 2x too fat
    # implausible: uuv's axial added mass rho pi r^2 = 60.06 has no length (kg/m taken as kg) and its transverse drag uses r L, not 2 r L
    # implausible: added mass up to 60.06 kg is 8.9x the link's mass (6.722 kg)
    # implausible: added mass up to 60.06 kg is 30x the water the link displaces (1.992 kg); a slender body's transverse added mass is about its displaced water
  /upper_arm:
    # from /robot/gazebo[11]/plugin[@name='uuv_plugin']/link[@name='/upper_arm']
    volume: 0.0035867525954892433   # <volume>, m^3
    cob: [0.0, 0.0, 0.0]   # no <center_of_buoyancy>: uuv applies buoyancy at the link origin
    added_mass:   # uuv cylinder model along x, r = 0.127829 m, L = 0.616809 m, rho 1028: added mass rho pi r^2 L across, rho pi r^2 along, rho pi r^2 L^3/12 for rotation across; drag 1/2 rho Cd r L across (Cd 0.74), 1/2 rho Cd pi r^2 along (Cd 0.87); placed at the link COM (uuv takes the velocity of the link origin and applies the force at the COM: the model needs one place for the body) and moved to the link origin; kg, kg m, kg m^2
      matrix:
        - [52.77178328683463, 0.0, 0.0, 0.0, -0.00010554356657366926, -0.9223452282872957]
        - [0.0, 32.550110877369185, 0.0, 6.510022175473836e-05, 0.0, 10.171942199288747]
        - [0.0, 0.0, 32.550110877369185, 0.5689108379146587, -10.171942199288747, 0.0]
        - [0.0, 6.510022175473836e-05, 0.5689108379146587, 0.009943423755272848, -0.17778520575916873, 2.0343884398577492e-05]
        - [-0.00010554356657366926, 0.0, -10.171942199288747, -0.17778520575916873, 4.210725316216208, 1.8446904565745914e-06]
        - [-0.9223452282872957, 10.171942199288747, 0.0, 2.0343884398577492e-05, 1.8446904565745914e-06, 4.226846065905127]
    # drag: quadratic damping [22.955725729773068, 29.989894099137963, 29.989894099137963] N s^2/m^2 (x, y, z; the shape model) at [0.312501, 0.017478, -2.0e-06], as cross-flow cylinders through it, as long as the body along each axis [0.616809, 0.255658, 0.255658] m
    cylinders:
      - {from: [0.004096499999999947, 0.017478, -2.0e-06], to: [0.6209055, 0.017478, -2.0e-06], radius: 0.127829, cd: 0.22839198878231165}
      - {from: [0.312501, -0.110351, -2.0e-06], to: [0.312501, 0.145307, -2.0e-06], radius: 0.21811675000000003, cd: 0.20022555762262925}
      - {from: [0.312501, 0.017478, -0.127831], to: [0.312501, 0.017478, 0.127827], radius: 0.21811675000000003, cd: 0.20022555762262925}
    # implausible: buoyancy at the link origin, 0.313 m from the COM: an arm link's origin is on its joint axis, so its buoyancy gives no torque about that joint; the COM (or a measured centre) is the better guess
    # implausible: uuv takes the smallest <box> side 0.127829 m as the radius (not half of it): the body is modelled 2x too fat
    # implausible: uuv's axial added mass rho pi r^2 = 52.77 has no length (kg/m taken as kg) and its transverse drag uses r L, not 2 r L
    # implausible: added mass up to 52.77 kg is 4.2x the link's mass (12.44 kg)
    # implausible: added mass up to 52.77 kg is 14x the water the link displaces (3.687 kg); a slender body's transverse added mass is about its displaced water
  /elbow_link:
    # from /robot/gazebo[11]/plugin[@name='uuv_plugin']/link[@name='/elbow_link']
    volume: 0.0029728706669208114   # <volume>, m^3
    cob: [0.0, 0.0, 0.0]   # no <center_of_buoyancy>: uuv applies buoyancy at the link origin
    added_mass:   # uuv cylinder model along x, r = 0.155124 m, L = 0.245312 m, rho 1028: added mass rho pi r^2 L across, rho pi r^2 along, rho pi r^2 L^3/12 for rotation across; drag 1/2 rho Cd r L across (Cd 0.63), 1/2 rho Cd pi r^2 along (Cd 0.91); placed at the link COM (uuv takes the velocity of the link origin and applies the force at the COM: the model needs one place for the body) and moved to the link origin; kg, kg m, kg m^2
      matrix:
        - [77.71430671884579, 0.0, 0.0, 0.0, 0.0, 5.80331585422981]
        - [0.0, 19.064252009813497, 0.0, 0.0, 0.0, 2.3881597850173266]
        - [0.0, 0.0, 19.064252009813497, -1.423623018832823, -2.3881597850173266, 0.0]
        - [0.0, 0.0, -1.423623018832823, 0.10630904893134106, 0.1783358319461689, 0.0]
        - [0.0, 0.0, -2.3881597850173266, 0.17833583194616887, 0.3947663985699074, 0.0]
        - [5.80331585422981, 2.3881597850173266, 0.0, 0.0, 0.0, 0.8281290099845184]
    # drag: quadratic damping [35.36000955707484, 12.32257461474816, 12.32257461474816] N s^2/m^2 (x, y, z; the shape model) at [0.125269, -0.074675, 0.0], as cross-flow cylinders through it, as long as the body along each axis [0.245312, 0.310248, 0.310248] m
    cylinders:
      - {from: [0.125269, -0.22979900000000003, 0.0], to: [0.125269, 0.080449, 0.0], radius: 0.13889, cd: 0.39912533399081235}
      - {from: [0.125269, -0.074675, -0.155124], to: [0.125269, -0.074675, 0.155124], radius: 0.13889, cd: 0.39912533399081235}
    # not represented: per-axis drag [35.36000955707484, 12.32257461474816, 12.32257461474816] is not a sum of cross-flow terms; the cylinders give [35.36000955707484, 17.68000477853742, 17.68000477853742]
    # implausible: buoyancy at the link origin, 0.146 m from the COM: an arm link's origin is on its joint axis, so its buoyancy gives no torque about that joint; the COM (or a measured centre) is the better guess
    # implausible: uuv takes the smallest <box> side 0.155124 m as the radius (not half of it): the body is modelled 2x too fat
    # implausible: uuv's axial added mass rho pi r^2 = 77.71 has no length (kg/m taken as kg) and its transverse drag uses r L, not 2 r L
    # implausible: added mass up to 77.71 kg is 7.5x the link's mass (10.31 kg)
    # implausible: added mass up to 77.71 kg is 25x the water the link displaces (3.056 kg); a slender body's transverse added mass is about its displaced water
  /forearm:
    # from /robot/gazebo[11]/plugin[@name='uuv_plugin']/link[@name='/forearm']
    volume: 0.002463222554965001   # <volume>, m^3
    cob: [0.0, 0.0, 0.0]   # no <center_of_buoyancy>: uuv applies buoyancy at the link origin
    added_mass:   # uuv cylinder model along x, r = 0.151455 m, L = 0.334827 m, rho 1028: added mass rho pi r^2 L across, rho pi r^2 along, rho pi r^2 L^3/12 for rotation across; drag 1/2 rho Cd r L across (Cd 0.68), 1/2 rho Cd pi r^2 along (Cd 0.85); placed at the link COM (uuv takes the velocity of the link origin and applies the force at the COM: the model needs one place for the body) and moved to the link origin; kg, kg m, kg m^2
      matrix:
        - [74.08157686966877, 0.0, 0.0, 0.0, 11.703318849269591, 0.0]
        - [0.0, 24.804512138540584, 0.0, -3.9185871403443895, 0.0, 0.0]
        - [0.0, 0.0, 24.804512138540584, 0.0, 0.0, 0.0]
        - [0.0, -3.9185871403443895, 0.0, 0.6190537064671282, 0.0, 0.0]
        - [11.703318849269591, 0.0, 0.0, 0.0, 2.080610640190111, 0.0]
        - [0.0, 0.0, 0.0, 0.0, 0.0, 0.23173433550999853]
    # drag: quadratic damping [31.484670169609224, 17.7245867625732, 17.7245867625732] N s^2/m^2 (x, y, z; the shape model) at [0.0, 0.0, 0.15797880314911714], as cross-flow cylinders through it, as long as the body along each axis [0.334827, 0.30291, 0.30291] m
    cylinders:
      - {from: [-0.1674135, 0.0, 0.15797880314911714], to: [0.1674135, 0.0, 0.15797880314911714], radius: 0.151455, cd: 0.038024331933337305}
      - {from: [0.0, -0.151455, 0.15797880314911714], to: [0.0, 0.151455, 0.15797880314911714], radius: 0.15943425, cd: 0.31708872783531916}
      - {from: [0.0, 0.0, 0.00652380314911713], to: [0.0, 0.0, 0.30943380314911717], radius: 0.15943425, cd: 0.31708872783531916}
    # implausible: buoyancy at the link origin, 0.158 m from the COM: an arm link's origin is on its joint axis, so its buoyancy gives no torque about that joint; the COM (or a measured centre) is the better guess
    # implausible: uuv takes the smallest <box> side 0.151455 m as the radius (not half of it): the body is modelled 2x too fat
    # implausible: uuv's axial added mass rho pi r^2 = 74.08 has no length (kg/m taken as kg) and its transverse drag uses r L, not 2 r L
    # implausible: added mass up to 74.08 kg is 8.7x the link's mass (8.546 kg)
    # implausible: added mass up to 74.08 kg is 29x the water the link displaces (2.532 kg); a slender body's transverse added mass is about its displaced water
  /wrist_link:
    # from /robot/gazebo[11]/plugin[@name='uuv_plugin']/link[@name='/wrist_link']
    volume: 0.0011247651956159941   # <volume>, m^3
    cob: [0.0, 0.0, 0.0]   # no <center_of_buoyancy>: uuv applies buoyancy at the link origin
    added_mass:   # uuv cylinder model along x, r = 0.122758 m, L = 0.219204 m, rho 1028: added mass rho pi r^2 L across, rho pi r^2 along, rho pi r^2 L^3/12 for rotation across; drag 1/2 rho Cd r L across (Cd 0.63), 1/2 rho Cd pi r^2 along (Cd 0.91); placed at the link COM (uuv takes the velocity of the link origin and applies the force at the COM: the model needs one place for the body) and moved to the link origin; kg, kg m, kg m^2
      matrix:
        - [48.667898737041725, 0.0, 0.0, 0.0, -0.0013140332659001266, -0.16099340902213402]
        - [0.0, 10.668198074754494, 0.0, 0.00028804134801837134, 0.0, 1.1096632909436634]
        - [0.0, 0.0, 10.668198074754494, 0.03529039923128787, -1.1096632909436634, 0.0]
        - [0.0, 0.00028804134801837134, 0.03529039923128787, 0.00011674841777349677, -0.003670766166441639, 2.996090885547891e-05]
        - [-0.0013140332659001266, 0.0, -1.1096632909436634, -0.003670766166441639, 0.15814036540514487, 4.346822043597619e-06]
        - [-0.16099340902213402, 1.1096632909436634, 0.0, 2.996090885547891e-05, 4.346822043597618e-06, 0.15867289612329188]
    # drag: quadratic damping [22.143893925353986, 8.71368683273424, 8.71368683273424] N s^2/m^2 (x, y, z; the shape model) at [0.104016, 0.003308, -2.7e-05], as cross-flow cylinders through it, as long as the body along each axis [0.219204, 0.245516, 0.245516] m
    cylinders:
      - {from: [0.104016, -0.11945, -2.7e-05], to: [0.104016, 0.126066, -2.7e-05], radius: 0.11618, cd: 0.3775893271024833}
      - {from: [0.104016, 0.003308, -0.122785], to: [0.104016, 0.003308, 0.122731], radius: 0.11618, cd: 0.3775893271024833}
    # not represented: per-axis drag [22.143893925353986, 8.71368683273424, 8.71368683273424] is not a sum of cross-flow terms; the cylinders give [22.143893925353986, 11.071946962676993, 11.071946962676993]
    # implausible: buoyancy at the link origin, 0.104 m from the COM: an arm link's origin is on its joint axis, so its buoyancy gives no torque about that joint; the COM (or a measured centre) is the better guess
    # implausible: uuv takes the smallest <box> side 0.122758 m as the radius (not half of it): the body is modelled 2x too fat
    # implausible: uuv's axial added mass rho pi r^2 = 48.67 has no length (kg/m taken as kg) and its transverse drag uses r L, not 2 r L
    # implausible: added mass up to 48.67 kg is 12x the link's mass (3.902 kg)
    # implausible: added mass up to 48.67 kg is 42x the water the link displaces (1.156 kg); a slender body's transverse added mass is about its displaced water
  /end_effector:
    # in no plugin block: no buoyancy, added mass or drag, as in the simulator
    volume: 0.0   # no plugin block
    added_mass: {ratio: 0.0}   # none
    cylinders: []   # no drag
  /finger_left:
    # in no plugin block: no buoyancy, added mass or drag, as in the simulator
    volume: 0.0   # no plugin block
    added_mass: {ratio: 0.0}   # none
    cylinders: []   # no drag
  /finger_tip_left:
    # in no plugin block: no buoyancy, added mass or drag, as in the simulator
    volume: 0.0   # no plugin block
    added_mass: {ratio: 0.0}   # none
    cylinders: []   # no drag
  /finger_right:
    # in no plugin block: no buoyancy, added mass or drag, as in the simulator
    volume: 0.0   # no plugin block
    added_mass: {ratio: 0.0}   # none
    cylinders: []   # no drag
  /finger_tip_right:
    # in no plugin block: no buoyancy, added mass or drag, as in the simulator
    volume: 0.0   # no plugin block
    added_mass: {ratio: 0.0}   # none
    cylinders: []   # no drag
