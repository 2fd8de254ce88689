# The thesis robot without errors: thesis.yaml with every error and noise term at 0 (wheel
# diameters, base width, slip, gyro bias / random walk / noise, accelerometer, magnetometer noise,
# sonar range noise). The physics stays: the 30 degree cone, specular reflection, crosstalk,
# encoder quantisation, motor lag and the indoor magnetic disturbances (a property of the building,
# not of the robot). A map made with this robot shows what the mapping alone gets wrong.
# Units: metres, seconds, degrees where the key says _deg. Errors are fractions of nominal.
name: thesis_ideal
drive:
  wheel_diameter_m: 0.042
  base_width_m: 0.150
  robot_radius_m: 0.100
  counts_per_rev: 48           # quadrature transitions per wheel turn (12 cycles x 4)
  encoder: quadrature
  encoder_on_motor_shaft: false
  gear_ratio: 48               # TT-style gear motor, 1:48
  max_motor_rpm: 9600          # 200 rpm at the wheel, 0.44 m/s
  motor_tau_s: 0.05
  left_diameter_error: 0.0
  right_diameter_error: 0.0
  base_width_error: 0.0
  slip_sigma_sqrt_m: 0.0
sonar:
  cone_full_deg: 30            # thesis measured 20-33 degrees
  rays: 9
  critical_angle_deg: 30
  noise_frac: 0.0
  min_range_m: 0.02
  max_range_m: 4.0
  temperature_c: 20
  timeout_us: 38000
  crosstalk: true
  crosstalk_window_us: 25000
  crosstalk_max_sep_deg: 50
  # [x_m, y_m, yaw_deg] on a ring of radius 0.09 m
  mounts:
    - [ 0.090,  0.000,    0]
    - [ 0.064,  0.064,   45]
    - [ 0.000,  0.090,   90]
    - [-0.064,  0.064,  135]
    - [-0.090,  0.000,  180]
    - [-0.064, -0.064, -135]
    - [ 0.000, -0.090,  -90]
    - [ 0.064, -0.064,  -45]
imu:
  gyro_rate_hz: 200
  accel_rate_hz: 200
  mag_rate_hz: 50
  gyro_bias_sigma_rad_s: 0.0
  gyro_bias_rw_rad_s_sqrt_s: 0.0
  gyro_noise_rad_s: 0.0
  accel_bias_sigma_m_s2: 0.0
  accel_noise_m_s2: 0.0
  mag_noise_ut: 0.0
  earth_horizontal_ut: 20
  earth_vertical_ut: -44
  north_deg: 90
  disturbance_sources: 12
  disturbance_ut: 10
  disturbance_scale_m: 0.5
