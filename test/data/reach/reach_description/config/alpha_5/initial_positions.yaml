# Default initial positions for the ros2_control fake system
initial_positions:
  axis_a: 0
  axis_b: 0
  axis_c: 0
  axis_d: 1.5746
  axis_e: 0
