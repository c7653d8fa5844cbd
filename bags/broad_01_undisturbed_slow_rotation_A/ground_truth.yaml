source: 'broad: 01_undisturbed_slow_rotation_A.mat'
citation: D. Laidig, M. Caruso, A. Cereatti, T. Seel. BROAD - A Benchmark for Robust
  Inertial Orientation Estimation. Data 6(7), 2021. https://doi.org/10.3390/data6070072
licence: CC-BY-4.0
imu_frame: flu
rate_hz: 285.7142857142857
samples: 56940
reference_samples: 56778
reference_missing: 162
reference_shift_samples: 0
trim_s: null
conventions: accel m/s^2, gyro rad/s; reference xyzw, IMU to z-up world (ENU for BROAD)
frame_check:
  rest_samples: 21155
  up_angle_at_rest_deg: 0.353
  reference_lead_samples: 1
  rate_correlation: 0.9974
movement_intervals:
- - 33.796
  - 159.817
