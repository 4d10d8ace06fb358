<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>soft_gripper_ros</name>
  <version>0.1.0</version>
  <description>
    Digital twin of a soft-gripper test bench: emulated valves, pressure transducers, laser,
    tension sensor; soft-actuator plant models in the loop in simulated time; a grasp sequencer;
    rosbag2-compatible MCAP recording and replay.
  </description>
  <maintainer email="dev@soft-gripper-ros.invalid">soft_gripper_ros developers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every key below is a ROS 2 Kilted package or a rosdep key (test/test_rosdep_keys.py checks
       them against ../shared/ros/, extracted from ros/rosdistro). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <!-- optional at run time (no PyPI wheel): /tf is published where it imports -->
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>rmw_fastrtps_cpp</exec_depend>
  <!-- launch/bench.launch.py (ros2 launch soft_gripper_ros bench.launch.py) -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- pip key; installs mcap-ros2-support and the mcap library it depends on (bag writer/reader) -->
  <exec_depend>mcap-ros2-support</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-rosbags-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
