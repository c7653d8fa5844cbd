<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>uav_attitude_est</name>
  <version>0.1.0</version>
  <description>
    Roll and pitch estimation of a UAV from an IMU: inclinometer, per-axis and bias-augmented Kalman
    filters, and the Batista et al. (2011) time-varying Kalman filter, as ROS 2 nodes (imu_characterizer,
    inclinometer, kf_estimator) with offline bag replay, play and record tools.
  </description>
  <maintainer email="maintainers@uav-attitude-est.invalid">uav_attitude_est maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- ROS 2 client library and messages -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <!-- Python libraries (rosdep keys of ros/rosdistro rosdep/python.yaml) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- python3-numba resolves on Debian and on Ubuntu bionic/focal; on noble install python3-numba with apt
       or numba with pip, and pass skip-keys python3-numba to rosdep install (README). -->
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rosbags and mcap (the bag tools only, not the nodes) have no rosdep key and no Debian/Ubuntu
       package: pip install rosbags mcap tqdm (README). -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
