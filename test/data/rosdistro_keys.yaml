# An excerpt of ros/rosdistro (https://github.com/ros/rosdistro), commit 8468e88ccd523427f9131e39d2af0938f1c298b2
# (2026-08-22), written by scripts/rosdistro_keys.py: the keys uwarm_manip's package.xml names.
# rosdep: key -> the rosdep file and its debian / ubuntu rules; jazzy: ROS package -> the
# jazzy/distribution.yaml repository that releases it.
#
# rosdistro's licence (its LICENSE file):
#   BSD 3-Clause License
#
#   Copyright (c) Open Source Robotics Foundation, Inc.
#
#   Redistribution and use in source and binary forms, with or without
#   modification, are permitted provided that the following conditions are met:
#
#   1. Redistributions of source code must retain the above copyright notice, this
#      list of conditions and the following disclaimer.
#
#   2. Redistributions in binary form must reproduce the above copyright notice,
#      this list of conditions and the following disclaimer in the documentation
#      and/or other materials provided with the distribution.
#
#   3. Neither the name of the copyright holder nor the names of its
#      contributors may be used to endorse or promote products derived from
#      this software without specific prior written permission.
#
#   THIS SOFTWARE IS PROVIDED BY THE COPYRIGHT HOLDERS AND CONTRIBUTORS "AS IS"
#   AND ANY EXPRESS OR IMPLIED WARRANTIES, INCLUDING, BUT NOT LIMITED TO, THE
#   IMPLIED WARRANTIES OF MERCHANTABILITY AND FITNESS FOR A PARTICULAR PURPOSE ARE
#   DISCLAIMED. IN NO EVENT SHALL THE COPYRIGHT HOLDER OR CONTRIBUTORS BE LIABLE
#   FOR ANY DIRECT, INDIRECT, INCIDENTAL, SPECIAL, EXEMPLARY, OR CONSEQUENTIAL
#   DAMAGES (INCLUDING, BUT NOT LIMITED TO, PROCUREMENT OF SUBSTITUTE GOODS OR
#   SERVICES; LOSS OF USE, DATA, OR PROFITS; OR BUSINESS INTERRUPTION) HOWEVER
#   CAUSED AND ON ANY THEORY OF LIABILITY, WHETHER IN CONTRACT, STRICT LIABILITY,
#   OR TORT (INCLUDING NEGLIGENCE OR OTHERWISE) ARISING IN ANY WAY OUT OF THE USE
#   OF THIS SOFTWARE, EVEN IF ADVISED OF THE POSSIBILITY OF SUCH DAMAGE.
jazzy:
  ament_index_python: ament_index
  builtin_interfaces: rcl_interfaces
  diagnostic_msgs: common_interfaces
  fastcdr: fastcdr
  geometry_msgs: common_interfaces
  launch: launch
  launch_ros: launch_ros
  launch_xml: launch
  nav_msgs: common_interfaces
  pinocchio: pinocchio
  rclpy: rclpy
  ros2launch: launch_ros
  rosidl_typesupport_fastrtps_cpp: rosidl_typesupport_fastrtps
  sensor_msgs: common_interfaces
  std_msgs: common_interfaces
  visualization_msgs: common_interfaces
  xacro: xacro
rosdep:
  eigen:
    debian:
    - libeigen3-dev
    file: rosdep/base.yaml
    ubuntu:
    - libeigen3-dev
  fmt:
    debian:
    - libfmt-dev
    file: rosdep/base.yaml
    ubuntu:
    - libfmt-dev
  mcap-ros2-support:
    debian:
      pip:
        packages:
        - mcap-ros2-support
    file: rosdep/python.yaml
    ubuntu:
      pip:
        packages:
        - mcap-ros2-support
  pybind11-dev:
    debian:
    - pybind11-dev
    file: rosdep/base.yaml
    ubuntu:
    - pybind11-dev
  python3-hypothesis:
    debian:
    - python3-hypothesis
    file: rosdep/python.yaml
    ubuntu:
    - python3-hypothesis
  python3-lark-parser:
    debian:
      '*':
      - python3-lark
      buster:
      - python3-lark-parser
      stretch:
      - python3-lark-parser
    file: rosdep/python.yaml
    ubuntu:
      '*':
      - python3-lark
      bionic:
      - python3-lark-parser
  python3-matplotlib:
    debian:
    - python3-matplotlib
    file: rosdep/python.yaml
    ubuntu:
    - python3-matplotlib
  python3-mypy:
    debian:
      '*':
      - python3-mypy
      stretch:
      - mypy
    file: rosdep/python.yaml
    ubuntu:
    - python3-mypy
  python3-numpy:
    debian:
    - python3-numpy
    file: rosdep/python.yaml
    ubuntu:
    - python3-numpy
  python3-psutil:
    debian:
    - python3-psutil
    file: rosdep/python.yaml
    ubuntu:
    - python3-psutil
  python3-pytest:
    debian:
    - python3-pytest
    file: rosdep/python.yaml
    ubuntu:
    - python3-pytest
  python3-pytest-timeout:
    debian:
    - python3-pytest-timeout
    file: rosdep/python.yaml
    ubuntu:
    - python3-pytest-timeout
  python3-rosbags-pip:
    debian:
      pip:
        packages:
        - rosbags
    file: rosdep/python.yaml
    ubuntu:
      pip:
        packages:
        - rosbags
  python3-ruff-pip:
    debian:
      pip:
        packages:
        - ruff
    file: rosdep/python.yaml
    ubuntu:
      pip:
        packages:
        - ruff
  python3-scipy:
    debian:
    - python3-scipy
    file: rosdep/python.yaml
    ubuntu:
    - python3-scipy
  python3-yaml:
    debian:
    - python3-yaml
    file: rosdep/python.yaml
    ubuntu:
    - python3-yaml
