# titan-default: the paper's parafoil, deployed at 40 km, guided to a target at the NED origin.
#
# Every field below is also the built-in default, so an empty file means this scenario.
# Units are SI and in every field name; angles are degrees only where a name says `_deg`.
# Frame: North-East-Down local tangent frame at the target (x north, y east, z down).
name: titan-default

environment:
  # Corrected Yelle exponential fit (docs/physics.md correction 1): rho = 5.43 exp(-h / 19.5 km).
  # Alternatives: `model: huygens` (built-in HASI table) or `model: table` with `file: x.csv`.
  atmosphere:
    model: exponential
    rho0_kg_m3: 5.43
    scale_height_m: 19500.0
  density_scale: 1.0
  gravity:
    model: inverse_square
    gm_m3_s2: 8.978137e12
    radius_m: 2574760.0
  wind:
    # Corrected Lorenz logistic zonal profile (docs/physics.md correction 2), blowing toward the east,
    # fitted to the Huygens Doppler winds below 60 km: W(40 km) = 17.7 m/s, W(10 km) = 1.67 m/s.
    profile:
      model: logistic
      w300_m_s: 46.5
      z0_m: 45200.0
      scale_length_m: 10700.0
    meridional_m_s: 0.0
    # Seeded perturbations (docs/physics.md section 6); `titan-sim env` shows the mean wind only.
    perturbations:
      large_scale:
        enabled: true
        sigma_aloft_m_s: 2.0
        sigma_low_m_s: 0.75
        low_layer_top_m: 5000.0
        transition_depth_m: 5000.0
        correlation_length_m: 3000.0
        grid_spacing_m: 500.0
        top_altitude_m: 200000.0
      turbulence:
        enabled: true
        sample_interval_s: 0.1
        boundary_layer_depth_m: 300.0
        sigma_boundary_m_s: 0.1
        sigma_aloft_m_s: 0.3
        length_scale_aloft_m: 533.4
        min_length_scale_m: 10.0
      gusts: []

vehicle:
  # Paper Table 4 (with Table 1's derived quantities) and docs/physics.md corrections 5, 6.
  canopy:
    span_m: 3.07
    chord_m: 1.02
    thickness_m: 0.075
    arc_height_m: 0.164
    line_length_m: 1.84
    rigging_deg: -12.0
    anhedral_deg: 47.74
    mass_kg: 1.4
  payload:
    length_m: 0.5
    width_m: 0.5
    height_m: 0.5
    mass_kg: 200.0
    drag_coefficient: 0.4
    harness_length_m: 1.0
  # Paper Table 3 (the NPS "Snowflake" set), the coefficients "used in the simulations"; per
  # radian, and per unit deflection fraction for the controls (full deflection = 0.16 m
  # trailing-edge pull). Table 2's inlet (0.07), line (0.019) and roughness (0.004) drag are
  # build-up terms for a panel-method polar, already inside Table 3's flight-identified C_D0
  # (docs/physics.md correction 10): set them here only over such a polar.
  aero:
    c_drag_0: 0.25
    c_drag_alpha2: 0.12
    c_drag_delta_s: 0.1
    c_drag_inlet: 0.0
    c_drag_lines: 0.0
    c_drag_roughness: 0.0
    c_side_beta: -0.23
    c_lift_0: 0.091
    c_lift_alpha: 0.9
    c_lift_delta_s: 0.15
    c_pitch_0: 0.35
    c_pitch_alpha: -0.72
    c_pitch_q: -1.49
    c_roll_beta: -0.036
    c_roll_p: -0.84
    c_roll_r: -0.082
    c_roll_delta_a: -0.0035
    c_yaw_beta: -0.0015
    c_yaw_p: -0.082
    c_yaw_r: -0.27
    c_yaw_delta_a: 0.0115
  actuator:
    max_deflection: 1.0
    rate_limit_per_s: 1.0
    time_constant_s: 0.25
  munk_moment: false
  enclosed_air: true
  # `model:` rigid_6dof (the default), point_mass (docs/physics.md section 25), or the
  # canopy-payload multibody models multibody_9dof | multibody_8dof (section 27). Those two take
  # an optional joint section (shown with its defaults; refused with the single-body models;
  # the bend terms are 9-DOF only):
  #   joint: {yaw_stiffness_n_m_rad: 17.0, yaw_damping_n_m_s_rad: 1.0,
  #           bend_stiffness_n_m_rad: 0.0, bend_damping_n_m_s_rad: 0.0}

mission:
  # Huygens' landing site (10.25 deg S, 192.3 deg W), used only to report latitude/longitude;
  # the longitude is east.
  target:
    latitude_deg: -10.25
    longitude_deg: 167.7
  # The paper starts at {-30, 30, 40} km in a frame whose x axis lies along the strong wind:
  # 30 km upwind and 30 km crosswind of the target. Titan's strong wind is zonal and blows east,
  # so in NED the same geometry puts the deployment 30 km west and 30 km south of the target.
  initial:
    north_m: -30000.0
    east_m: -30000.0
    altitude_m: 40000.0
    airspeed_m_s: 22.0
    heading_deg: 45.0
  max_flight_time_s: 20000.0
  # The Huygens-like baseline (`titan-sim mc --baseline`): the same deployment under an
  # unguided parachute with Huygens' stabilizer mass per drag area (docs/physics.md section 5).
  baseline_mass_per_drag_area_kg_m2: 41.6

# The flight computer's design: all the GNC knows besides its measurements. Its planning model
# is the nominal vehicle's trim at the nominal deployment altitude (never a run's dispersed
# vehicle); it learns the real glide in flight.
gnc:
  # `off` holds off_delta_a / off_delta_s: the unguided comparison.
  mode: guided
  off_delta_a: 0.0
  off_delta_s: 0.0
  rate_hz: 10.0
  # The sensor suite as designed (docs/physics.md section 20): the hardware each run flies
  # (each run draws its own turn-on biases, scale factors, misalignments and map-registration
  # error from the sensors' streams) and, without the fixed biases, the models the GNC's
  # navigation filter assumes. The GNC has no velocity or heading sensor: it navigates on the
  # IMU, corrected by the camera TRN, the radar altimeter and the pitot.
  sensors:
    imu:                          # strapdown IMU: msl_ln200s | tactical_mems | navigation_grade
      grade: msl_ln200s           # the LN-200S family (the paper: MSL's EDL IMU as the bound)
    pitot:                        # airspeed, 1-sigma: white noise, per-run bias and scale factor
      sigma_m_s: 0.2
      bias_sigma_m_s: 0.1
      scale_factor_sigma: 0.01
    altimeter:                    # Huygens: lock from 34 km to 150 m (correction 8), error 2.4%
      max_range_m: 34000.0
      min_range_m: 150.0
      relative_sigma_high: 0.05   # paper eq. 12: 2-5% of the indicated height
      relative_sigma_low: 0.02
      switch_altitude_m: 5000.0
      relative_bias: 0.0          # a fixed bias the GNC does not know
      relative_bias_sigma: 0.024  # per-run bias (Huygens' 2.4%), estimated by the filter
    nav_fix:                      # descent camera terrain-relative navigation (TRN)
      rate_hz: 1.0
      ifov_mrad: 1.0              # pixel footprint = range x IFOV
      match_sigma_px: 0.5         # image-to-map matching error
      floor_sigma_m: 5.0
      registration_sigma_m: 10.0  # per-run map-registration error, estimated by the filter
      bias_north_m: 0.0           # fixed map-tie errors the GNC does not know
      bias_east_m: 0.0
      max_altitude_m: 40000.0     # the paper: a descent camera sees the surface up to 40 km
      half_fov_deg: 30.0
      min_textured_fraction: 0.3  # no fix over liquid or featureless ground
      latency_s: 0.5
      outage_windows_s: []        # [[start, end], ...] s after deployment
      outage_probability: 0.05    # failed image matches
    handover:                     # entry navigation's error at parafoil deployment, 1-sigma
      position_sigma_m: 100.0
      altitude_sigma_m: 100.0
      velocity_sigma_m_s: 0.5
      tilt_sigma_deg: 0.5
      yaw_sigma_deg: 1.0
  # The planner's a-priori wind profile: `nominal` (this scenario's own mean logistic profile),
  # `{model: logistic, w300_m_s, z0_m, scale_length_m[, toward_deg]}` or `{model: none}`.
  wind_prior:
    model: nominal
  # The onboard density model rho0 exp(-h / H) (corrected paper eq. 2, docs/physics.md
  # correction 1), the flight computer's own: the run's atmosphere may differ.
  density_model:
    rho0_kg_m3: 5.43
    scale_height_m: 19531.25
  # The planner's point mass: `nominal_trim` (the nominal vehicle's trim at the nominal
  # deployment altitude) or `{model: coefficients, cl, cd}`. Calibrated in flight either way.
  planning_vehicle:
    model: nominal_trim
  # The planner's quasi-steady descent steps, s: above the terminal approach and in it.
  planner:
    step_s: 4.0
    terminal_step_s: 1.0
  # The brake monitor (docs/physics.md section 28): finds a stuck or broken line from the turn
  # response and steers with the other line alone.
  fault_detection:
    brakes: true

# What `titan-sim mc` scatters from run to run (each quantity from its own random stream).
# Distributions: {model: fixed, value}, {model: uniform, min, max},
# {model: normal, mean, sigma[, min][, max]}. Offsets add; `_scale` factors multiply.
# Also available: deploy_altitude_m, deploy_heading_deg, deploy_airspeed_m_s, wind_z0_scale,
# wind_length_scale, turbulence_scale, sensor_noise_scale, altimeter_bias (relative),
# nav_fix_bias_m (north and east each), drogue_drag_area_scale, fault_at_s and
# fault_below_altitude_m (offsets of every `faults:` trigger). Dispersions change the truth
# only: the GNC flies the nominal design.
dispersions:
  # The paper's Monte Carlo: deployment points on a 5 km disk about the nominal one.
  deploy_position:
    model: disk
    radius_m: 5000.0
  wind_speed_scale:
    model: normal
    mean: 1.0
    sigma: 0.1
    min: 0.6
    max: 1.4
  wind_meridional_m_s:
    model: normal
    mean: 0.0
    sigma: 1.0
  density_scale:
    model: normal
    mean: 1.0
    sigma: 0.03
    min: 0.85
    max: 1.15
  # A vehicle not yet flown on Titan: Table 3 is another canopy's flight-identified set
  # (docs/physics.md correction 9), the payload mass is a design estimate.
  lift_scale:
    model: uniform
    min: 0.9
    max: 1.1
  drag_scale:
    model: uniform
    min: 0.9
    max: 1.1
  payload_mass_scale:
    model: uniform
    min: 0.95
    max: 1.05

integration:
  # One RK4 step per two GNC ticks, the second tick at the step's midpoint (at most two GNC
  # periods). Justified by `cargo run --release -p titan-sim --example step_check`: halving it
  # moves the landing point of 20 sampled runs by a median of 1.1 m and at most 10.1 m (run 2,
  # which lands 4.2 and 6.3 m from the target: the closed loop's decisions, the landing
  # accuracy itself, not an integration error that grows). Stable with margin: the
  # fastest root of the linearised dynamics, -11.8 /s at the surface (`titan-sim trim --alt
  # 0`), gives |lambda dt| = 2.4 against RK4's limit of 2.79.
  step_s: 0.2

# Hardware faults injected into every run (none by default; docs/physics.md section 28). Each
# entry: `kind`, one trigger (`at_s`: simulation time, s; or `below_altitude_m`: the first GNC
# tick at or below this true altitude, m), and where the kind takes them `side`, `sensor`,
# `duration_s` (s). The GNC is not told; it finds what a flight computer could.
# faults:
#   - {kind: brake_stuck, side: right, at_s: 600}           # that winch holds its pull
#   - {kind: brake_broken, side: left, below_altitude_m: 2000}  # that line pulls nothing
#   - {kind: trn_outage, at_s: 300, duration_s: 120}        # no TRN fixes in the window
#   - {kind: altimeter_failure, below_altitude_m: 5000}     # no more altimeter readings
#   - {kind: sensor_nan, sensor: velocity, at_s: 900}       # velocity | air_data | altimeter
#   - {kind: sensor_frozen, sensor: air_data, at_s: 900, duration_s: 60}
