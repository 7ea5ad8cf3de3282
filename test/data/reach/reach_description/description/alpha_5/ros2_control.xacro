<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <xacro:macro name="alpha_5_system"
               params="prefix serial_port initial_positions_file joint_limits_file use_sim:=^|false use_mock_hardware:=^true">

    <!-- load the initial positions for simulation -->
    <xacro:property name="initial_positions_file"
                    default="$(arg initial_positions_file)" />
    <xacro:property name="initial_positions"
                    value="${xacro.load_yaml(initial_positions_file)['initial_positions']}" />

    <!-- load the joint limits -->
    <xacro:property name="joint_limits_file"
                    default="$(arg joint_limits_file)" />
    <xacro:property name="joint_limits"
                    value="${xacro.load_yaml(joint_limits_file)['joint_limits']}" />

    <ros2_control name="ReachAlpha5"
                  type="system">

      <!-- use the GazeboSimSystem for simulation -->
      <xacro:if value="$(arg use_sim)">
        <hardware>
          <plugin>gz_ros2_control/GazeboSimSystem</plugin>
        </hardware>
      </xacro:if>

      <!-- use either the mock interface or real interface if not using simulation -->
      <xacro:unless value="$(arg use_sim)">
        <hardware>
          <xacro:if value="${use_mock_hardware}">
            <plugin>mock_components/GenericSystem</plugin>
          </xacro:if>
          <xacro:unless value="${use_mock_hardware}">
            <plugin>reach_hardware/Alpha5Hardware</plugin>
            <param name="serial_port">${serial_port}</param>
          </xacro:unless>
        </hardware>
      </xacro:unless>

      <!-- joints -->
      <!-- we need to include the device ID parameter for ros2_control -->
      <joint name="${prefix}axis_a">
        <param name="device_id">1</param>
        <command_interface name="position">
          <param name="min">${joint_limits['axis_a']['min_position']}</param>
          <param name="max">${joint_limits['axis_a']['max_position']}</param>
        </command_interface>
        <command_interface name="velocity">
          <param name="min">-0.003</param>
          <param name="max">0.003</param>
        </command_interface>
        <command_interface name="effort" />
        <state_interface name="position">
          <param name="initial_value">${initial_positions['axis_a']}</param>
        </state_interface>
        <state_interface name="velocity">
          <param name="initial_value">0.0</param>
        </state_interface>
        <state_interface name="effort">
          <param name="initial_value">0.0</param>
        </state_interface>
      </joint>

      <joint name="${prefix}axis_b">
        <param name="device_id">2</param>
        <command_interface name="position">
          <param name="min">${joint_limits['axis_b']['min_position']}</param>
          <param name="max">${joint_limits['axis_b']['max_position']}</param>
        </command_interface>
        <command_interface name="velocity">
          <param name="min">-0.8726646</param>
          <param name="max">0.8726646</param>
        </command_interface>
        <command_interface name="effort" />
        <state_interface name="position">
          <param name="initial_value">${initial_positions['axis_b']}</param>
        </state_interface>
        <state_interface name="velocity">
          <param name="initial_value">0.0</param>
        </state_interface>
        <state_interface name="effort">
          <param name="initial_value">0.0</param>
        </state_interface>
      </joint>

      <joint name="${prefix}axis_c">
        <param name="device_id">3</param>
        <command_interface name="position">
          <param name="min">${joint_limits['axis_c']['min_position']}</param>
          <param name="max">${joint_limits['axis_c']['max_position']}</param>
        </command_interface>
        <command_interface name="velocity">
          <param name="min">-0.5235988</param>
          <param name="max">0.5235988</param>
        </command_interface>
        <command_interface name="effort" />
        <state_interface name="position">
          <param name="initial_value">${initial_positions['axis_c']}</param>
        </state_interface>
        <state_interface name="velocity">
          <param name="initial_value">0.0</param>
        </state_interface>
        <state_interface name="effort">
          <param name="initial_value">0.0</param>
        </state_interface>
      </joint>

      <joint name="${prefix}axis_d">
        <param name="device_id">4</param>
        <command_interface name="position">
          <param name="min">${joint_limits['axis_d']['min_position']}</param>
          <param name="max">${joint_limits['axis_d']['max_position']}</param>
        </command_interface>
        <command_interface name="velocity">
          <param name="min">-0.5235988</param>
          <param name="max">0.5235988</param>
        </command_interface>
        <command_interface name="effort" />
        <state_interface name="position">
          <param name="initial_value">${initial_positions['axis_d']}</param>
        </state_interface>
        <state_interface name="velocity">
          <param name="initial_value">0.0</param>
        </state_interface>
        <state_interface name="effort">
          <param name="initial_value">0.0</param>
        </state_interface>
      </joint>

      <joint name="${prefix}axis_e">
        <param name="device_id">5</param>
        <command_interface name="position">
          <param name="min">${joint_limits['axis_e']['min_position']}</param>
          <param name="max">${joint_limits['axis_e']['max_position']}</param>
        </command_interface>
        <command_interface name="velocity">
          <param name="min">-0.5235988</param>
          <param name="max">0.5235988</param>
        </command_interface>
        <command_interface name="effort" />
        <state_interface name="position">
          <param name="initial_value">${initial_positions['axis_e']}</param>
        </state_interface>
        <state_interface name="velocity">
          <param name="initial_value">0.0</param>
        </state_interface>
        <state_interface name="effort">
          <param name="initial_value">0.0</param>
        </state_interface>
      </joint>

    </ros2_control>

  </xacro:macro>

</robot>
