rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    citation: PX4 flight log sample.ulg (PX4 on AUAV_X21)
    licence: BSD-3-Clause
    source: 'px4: sample.ulg'
  duration:
    nanoseconds: 68919199000
  files:
  - duration:
      nanoseconds: 68919199000
    message_count: 23531
    path: px4_sample.mcap
    starting_time:
      nanoseconds_since_epoch: 112574307000
  message_count: 23531
  relative_file_paths:
  - px4_sample.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 112574307000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 17070
    topic_metadata:
      name: /imu/data_raw
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/Imu
      type_description_hash: 
        RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
  - message_count: 6461
    topic_metadata:
      name: /px4/vehicle_attitude
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/QuaternionStamped
      type_description_hash: 
        RIHS01_381add86c6c3160644d228ca342182c7fd6c7fab11c7a85ad817a9cc22dbac6e
  version: 9
