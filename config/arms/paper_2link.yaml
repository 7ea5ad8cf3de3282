# The 2-link example of Jun, Lee & Lee (2005), Section IV, as fixed in docs/model.md section 5.
# Two unit-length solid aluminium rods moving in the vertical plane. The paper's base frame has
# y up: gravity is [0, -9.81, 0] and the task space is the (x, y) plane.
# Inertia: thin rod (m L^2 / 12 about the COM), as the paper's eq. (31) uses.
# A solid-cylinder variant (adds m r^2 / 4) is paper_2link_solid.yaml.
arm:
  name: paper_2link
  base_frame: base_link
  gravity: [0.0, -9.81, 0.0]      # m/s^2, base frame (paper: vertical plane, y up)
  task_space: [x, y]              # planar arm: acceleration in the plane of motion
  tool: [0.0, 0.0, 0.0]           # the tip is the origin of D-H frame 2
fluid:
  density: 1000.0                 # kg/m^3, fresh water (paper Section IV-2)
  current: [0.0, 0.0, 0.0]        # m/s, still water
joints:
  - name: joint1
    type: revolute
    dh: {a: 1.0, alpha: 0.0, d: 0.0, theta: 0.0}   # unit-length link (paper Fig. 2)
    effort_limit: 5000.0                            # N m (paper: "N/m", read as N m)
    link:
      cylinder:
        radius: 0.1               # m (paper: round bar of radius 0.1 m)
        length: 1.0               # m, from joint 1 to joint 2
        specific_gravity: 2.7     # aluminium -> m = 2700 pi 0.1^2 = 84.823 kg
        cd: 1.1                   # paper: constant drag coefficient 1.1
        inertia: thin_rod
      added_mass: {ratio: 0.1}    # paper: added mass 10 % of the link's inertia (docs/model.md 6)
  - name: joint2
    type: revolute
    dh: {a: 1.0, alpha: 0.0, d: 0.0, theta: 0.0}
    effort_limit: 1500.0                            # N m
    link:
      cylinder:
        radius: 0.1
        length: 1.0
        specific_gravity: 2.7
        cd: 1.1
        inertia: thin_rod
      added_mass: {ratio: 0.1}
