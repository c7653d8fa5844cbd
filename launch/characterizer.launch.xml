<!--
  IMU characterization, as launch/characterizer.launch.py: imu_characterizer over a window, writing a params file.

    ros2 launch uav_attitude_est characterizer.launch.xml window_start:=20.0 window_end:=60.0 \
        output_file:=/tmp/imu_characterization.yaml

  The file is written by `ros2 service call /imu_characterizer/save std_srvs/srv/Trigger` and at shutdown.
  type="float" converts with float(): window_end takes "inf" (no end), not YAML's ".inf".
-->
<launch>
  <arg name="window_start" default="0.0" description="s"/>
  <arg name="window_end" default="inf" description="s (inf: no end)"/>
  <arg name="window_reference" default="first_message">
    <choice value="first_message"/>
    <choice value="absolute"/>
  </arg>
  <arg name="output_file" default="imu_characterization.yaml"/>
  <arg name="imu_frame" default="flu">
    <choice value="flu"/>
    <choice value="frd"/>
  </arg>
  <arg name="imu_topic" default="/imu/data_raw"/>

  <node pkg="uav_attitude_est" exec="imu_characterizer" name="imu_characterizer" output="screen">
    <param from="$(find-pkg-share uav_attitude_est)/config/imu_characterizer.yaml"/>
    <param name="window_start" value="$(var window_start)" type="float"/>
    <param name="window_end" value="$(var window_end)" type="float"/>
    <param name="window_reference" value="$(var window_reference)" type="str"/>
    <param name="output_file" value="$(var output_file)" type="str"/>
    <param name="imu_frame" value="$(var imu_frame)" type="str"/>
    <remap from="imu/data_raw" to="$(var imu_topic)"/>
  </node>
</launch>
