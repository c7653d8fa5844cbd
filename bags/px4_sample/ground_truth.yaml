source: 'px4: sample.ulg'
citation: PX4 flight log sample.ulg (PX4 on AUAV_X21)
licence: BSD-3-Clause
imu_frame: flu
rate_hz: null
samples: 17070
reference_samples: 0
reference_stamps: imu
reference_shift_samples: 0
trim_s: null
reference_missing: 17070
conventions: accel m/s^2, gyro rad/s, FLU axes (converted from PX4's FRD); orientations
  xyzw, IMU (FLU) to ENU (converted from PX4's FRD body to NED)
imu_source: sensor_combined
gyro_sample: mean rate over the interval ending at the stamp (median 4.000 ms), as
  PX4 logs it
accel_sample: mean specific force over the interval ending at the stamp (median 4.000
  ms); accelerometer stamps differ from the gyro's by up to 0 us (the gyro's are used)
clipping:
  accel: not in this log
  gyro: not in this log
ground_truth: none in this log
autopilot_topic: /px4/vehicle_attitude
orientation_topics:
  /px4/vehicle_attitude:
    from: vehicle_attitude
    what: 'PX4''s estimate: a reference'
    rate_hz: 83.34
    samples: 6461
    at_imu_stamps: 0.9997
log:
  sys_name: PX4
  ver_hw: AUAV_X21
  ver_sw: fd483321a5cf50ead91164356d15aa474643aa73
stamps: microsecond log timestamps
frame_check:
  against: /px4/vehicle_attitude
  rest_samples: 16125
  up_angle_at_rest_deg: 0.083
  reference_lead_samples: -2
  rate_correlation: 0.9979
