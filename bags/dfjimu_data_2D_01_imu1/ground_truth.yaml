source: 'dfjimu: data_2D_01.mat (IMU 1)'
citation: I. Weygers, M. Kok. Drift-Free Inertial Sensor-Based Joint Kinematics for
  Long-Term Arbitrary Movements. IEEE Sensors Journal 20(14), 2020; data as distributed
  with the dfjimu package (D. O. M. Weber, MIT)
licence: MIT
imu_frame: flu
rate_hz: 50.0
samples: 3069
reference_samples: 3069
reference_missing: 0
reference_shift_samples: 0
trim_s: null
conventions: accel m/s^2, gyro rad/s; reference xyzw, IMU to z-up world (ENU for BROAD)
frame_check:
  rest_samples: 108
  up_angle_at_rest_deg: 1.734
  reference_lead_samples: 0
  rate_correlation: 0.998
