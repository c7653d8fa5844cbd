source: 'justa: Justa_dataset.mat'
citation: J. Justa, V. Smidl, A. Hamacek. Fast AHRS Filter for Accelerometer, Magnetometer,
  and Gyroscope Combination with Separated Sensor Corrections. Sensors 20(14):3824,
  2020 (AHRS_Filter dataset, MIT)
licence: MIT
imu_frame: flu
rate_hz: null
samples: 6707
reference_samples: 6707
reference_missing: 0
reference_shift_samples: 0
trim_s: null
conventions: accel m/s^2, gyro rad/s; reference xyzw, IMU to z-up world (ENU for BROAD)
frame_check:
  rest_samples: 146
  up_angle_at_rest_deg: 1.023
  reference_lead_samples: 0
  rate_correlation: 0.9105
