rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    citation: I. Weygers, M. Kok. Drift-Free Inertial Sensor-Based Joint 
      Kinematics for Long-Term Arbitrary Movements. IEEE Sensors Journal 20(14),
      2020; data as distributed with the dfjimu package (D. O. M. Weber, MIT)
    licence: MIT
    source: 'dfjimu: data_2D_01.mat (IMU 1)'
  duration:
    nanoseconds: 61360000000
  files:
  - duration:
      nanoseconds: 61360000000
    message_count: 6138
    path: dfjimu_data_2D_01_imu1.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  message_count: 6138
  relative_file_paths:
  - dfjimu_data_2D_01_imu1.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 3069
    topic_metadata:
      name: /imu/data_raw
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/Imu
      type_description_hash: 
        RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
  - message_count: 3069
    topic_metadata:
      name: /ground_truth/orientation
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/QuaternionStamped
      type_description_hash: 
        RIHS01_381add86c6c3160644d228ca342182c7fd6c7fab11c7a85ad817a9cc22dbac6e
  version: 9
