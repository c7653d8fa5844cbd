<!--
  Estimator pipeline, as launch/estimator.launch.py: kf_estimator (and the inclinometer beside it) on one IMU topic.

    ros2 launch uav_attitude_est estimator.launch.xml mode:=batista imu_topic:=/imu/data_raw \
        params_file:=/path/to/imu_characterization.yaml

  Without params_file, the package's config/kf_estimator_<mode>.yaml (defaults) is used.
-->
<launch>
  <arg name="mode" default="batista" description="filter">
    <choice value="scalar"/>
    <choice value="augmented"/>
    <choice value="batista"/>
  </arg>
  <arg name="imu_topic" default="/imu/data_raw" description="sensor_msgs/Imu input"/>
  <arg name="params_file" default="$(find-pkg-share uav_attitude_est)/config/kf_estimator_$(var mode).yaml"
       description="kf_estimator params"/>
  <arg name="inclinometer" default="true" description="also run the inclinometer"/>
  <arg name="use_sim_time" default="false"/>

  <node pkg="uav_attitude_est" exec="kf_estimator" name="kf_estimator" output="screen">
    <param from="$(var params_file)"/>
    <param name="mode" value="$(var mode)" type="str"/>
    <param name="use_sim_time" value="$(var use_sim_time)" type="bool"/>
    <remap from="imu/data_raw" to="$(var imu_topic)"/>
  </node>
  <node pkg="uav_attitude_est" exec="inclinometer" name="inclinometer" output="screen" if="$(var inclinometer)">
    <param from="$(var params_file)"/>
    <param name="use_sim_time" value="$(var use_sim_time)" type="bool"/>
    <remap from="imu/data_raw" to="$(var imu_topic)"/>
  </node>
</launch>
