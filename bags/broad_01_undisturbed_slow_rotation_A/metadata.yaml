rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    citation: D. Laidig, M. Caruso, A. Cereatti, T. Seel. BROAD - A Benchmark 
      for Robust Inertial Orientation Estimation. Data 6(7), 2021. 
      https://doi.org/10.3390/data6070072
    licence: CC-BY-4.0
    source: 'broad: 01_undisturbed_slow_rotation_A.mat'
  duration:
    nanoseconds: 199286500000
  files:
  - duration:
      nanoseconds: 199286500000
    message_count: 113718
    path: broad_01_undisturbed_slow_rotation_A.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  message_count: 113718
  relative_file_paths:
  - broad_01_undisturbed_slow_rotation_A.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 56940
    topic_metadata:
      name: /imu/data_raw
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/Imu
      type_description_hash: 
        RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
  - message_count: 56778
    topic_metadata:
      name: /ground_truth/orientation
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/QuaternionStamped
      type_description_hash: 
        RIHS01_381add86c6c3160644d228ca342182c7fd6c7fab11c7a85ad817a9cc22dbac6e
  version: 9
