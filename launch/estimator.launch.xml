<!--
  Estimator pipeline, as launch/estimator.launch.py: kf_estimator (and the inclinometer beside it) on one IMU topic.

    ros2 launch uav_attitude_est estimator.launch.xml mode:=batista imu_topic:=/imu/data_raw \
        params_file:=/path/to/imu_characterization.yaml

  Without params_file, the package's config/kf_estimator_<mode>.yaml (defaults) is used. Without mode, the params
  file's mode runs (batista if it has none): params_file:=tuned.yaml runs the mode `tune` wrote there; mode:=...
  given overrides the file's. (A node's parameters cannot be conditional: two kf_estimator nodes, one started.
  namespace="": launch then keys the parameters given here by the node's name, not /**, and for rclpy a file's
  kf_estimator: entry beats a /** one whatever their order.)
-->
<launch>
  <arg name="mode" default="" description="filter; empty (default): the params file's mode, batista if it has none">
    <choice value=""/>
    <choice value="scalar"/>
    <choice value="augmented"/>
    <choice value="batista"/>
  </arg>
  <arg name="imu_topic" default="/imu/data_raw" description="sensor_msgs/Imu input"/>
  <!-- compared with a prefix: the XML front end does not read '' as an empty argument -->
  <let name="mode_given" value="$(not-equals x$(var mode) x)"/>
  <arg name="params_file"
       default="$(find-pkg-share uav_attitude_est)/config/kf_estimator_$(if $(var mode_given) $(var mode) batista).yaml"
       description="params file of both nodes (default: the package's config/kf_estimator_&lt;mode&gt;.yaml)"/>
  <arg name="inclinometer" default="true" description="also run the inclinometer"/>
  <arg name="use_sim_time" default="false"/>

  <node pkg="uav_attitude_est" exec="kf_estimator" name="kf_estimator" namespace="" output="screen" if="$(var mode_given)">
    <param from="$(var params_file)"/>
    <param name="mode" value="$(var mode)" type="str"/>
    <param name="use_sim_time" value="$(var use_sim_time)" type="bool"/>
    <remap from="imu/data_raw" to="$(var imu_topic)"/>
  </node>
  <node pkg="uav_attitude_est" exec="kf_estimator" name="kf_estimator" namespace="" output="screen" unless="$(var mode_given)">
    <param from="$(var params_file)"/>
    <param name="use_sim_time" value="$(var use_sim_time)" type="bool"/>
    <remap from="imu/data_raw" to="$(var imu_topic)"/>
  </node>
  <node pkg="uav_attitude_est" exec="inclinometer" name="inclinometer" namespace="" output="screen" if="$(var inclinometer)">
    <param from="$(var params_file)"/>
    <param name="use_sim_time" value="$(var use_sim_time)" type="bool"/>
    <remap from="imu/data_raw" to="$(var imu_topic)"/>
  </node>
</launch>
