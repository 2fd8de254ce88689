# The HandyBoard lab robot without errors: handyboard.yaml with every error and noise term at 0
# (wheel diameters, base width, slip, sonar range, light and ground sensor noise). The physics
# stays: the 30 degree cone, specular reflection, single-channel encoders, the motors' lag (host_sim
# drives the firmware's compile-time wheel geometry, see its note at start-up). A run with this
# robot shows what the firmware's odometry and the mapping alone get wrong.
# Units: metres, seconds, degrees where the key says _deg. Errors are fractions of nominal.
name: handyboard_ideal
drive:
  wheel_diameter_m: 0.056
  base_width_m: 0.120
  robot_radius_m: 0.090
  counts_per_rev: 16           # transitions per wheel turn (LEGO rotation-sensor style)
  encoder: single
  encoder_on_motor_shaft: false
  gear_ratio: 25
  max_motor_rpm: 3000          # 120 rpm at the wheel, 0.35 m/s
  motor_tau_s: 0.08
  left_diameter_error: 0
  right_diameter_error: 0
  base_width_error: 0
  slip_sigma_sqrt_m: 0
sonar:
  cone_full_deg: 30
  rays: 9
  critical_angle_deg: 30
  noise_frac: 0
  min_range_m: 0.02
  max_range_m: 4.0
  temperature_c: 20
  timeout_us: 38000
  crosstalk: false
  servo_mounts:
    - [0.050, 0.000, 0]        # on the servo horn, facing forward at servo angle 0
servo:
  min_deg: -90
  max_deg: 90
  slew_deg_s: 300
light:
  ambient_lux: 50
  fov_half_deg: 60
  noise_frac: 0
  lux_full_scale: 1000
  adc_max: 255
  inverted: true
  mounts:
    - [0.070,  0.030,  30]     # left eye
    - [0.070, -0.030, -30]     # right eye
ground:
  floor_reflectance: 0.8
  tape_reflectance: 0.1
  noise: 0
  adc_max: 255
  mounts:
    - [0.060, 0.000]
