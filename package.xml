<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tire_model</name>
  <version>0.1.0</version>
  <description>Transient single-contact-point Magic Formula (PAC2002 / MF 5.2) tire-force node: reads TYDEX .tir files, serves per-wheel tire wrenches.</description>
  <maintainer email="tire_model@example.com">tire_model developers</maintainer>
  <license>BSD-3-Clause</license>

  <!-- Every module that tire_model/ imports, checked by tests/test_install.py. README
       "Install" says why each is there. -->
  <!-- ROS 2 (tire_node, tire-demo, tire-bag record/play) -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <!-- the core -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <!-- figures (tire-rig, tire-demo, tire-bag compare plot) -->
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- tire-bag: the node YAML. rosbags (and mcap) have no rosdep key: README "Install"
       has the pip step (pip install rosbags). -->
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
