rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    citation: J. Justa, V. Smidl, A. Hamacek. Fast AHRS Filter for 
      Accelerometer, Magnetometer, and Gyroscope Combination with Separated 
      Sensor Corrections. Sensors 20(14):3824, 2020 (AHRS_Filter dataset, MIT)
    licence: MIT
    source: 'justa: Justa_dataset.mat'
  duration:
    nanoseconds: 89294866000
  files:
  - duration:
      nanoseconds: 89294866000
    message_count: 13414
    path: justa_Justa_dataset.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  message_count: 13414
  relative_file_paths:
  - justa_Justa_dataset.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 6707
    topic_metadata:
      name: /imu/data_raw
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/Imu
      type_description_hash: 
        RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
  - message_count: 6707
    topic_metadata:
      name: /ground_truth/orientation
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/QuaternionStamped
      type_description_hash: 
        RIHS01_381add86c6c3160644d228ca342182c7fd6c7fab11c7a85ad817a9cc22dbac6e
  version: 9
