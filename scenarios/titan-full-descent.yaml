# titan-full-descent: the whole descent, from drogue deployment at 140 km to touchdown.
#
# An unguided drogue (Huygens-stabilizer-like, m / CdA = 41.6 kg/m^2) falls fast through the
# windy upper atmosphere; at 40 km the parafoil opens and GNC steers it to the target.
# Atmosphere and winds are the Huygens measurements (docs/physics.md section 4: HASI densities and
# the Doppler zonal winds, built in), so the drogue drifts ~99 km east between 140 and 40 km.
# The entry point is placed 129 km west and 30 km south of the target, so that the parafoil
# opens about 30 km upwind and 30 km crosswind of it, as in the paper's 40 km case.
# Fields not given here take the defaults of `titan-sim scenario show`.
# Frame: North-East-Down local tangent frame at the target (x north, y east, z down).
name: titan-full-descent

environment:
  atmosphere:
    model: huygens
  wind:
    profile:
      model: huygens

mission:
  initial:
    north_m: -30000.0
    east_m: -129000.0
    altitude_m: 140000.0
    # Only used without a drogue stage; after the drogue the canopy opens at the drogue's
    # airspeed, pointing at the target.
    airspeed_m_s: 20.0
    heading_deg: 90.0
  drogue:
    enabled: true
    mass_per_drag_area_kg_m2: 41.6
    parafoil_deploy_altitude_m: 40000.0
  # The Huygens-like baseline: the same entry under Huygens' stabilizer all the way down.
  baseline_mass_per_drag_area_kg_m2: 41.6
  max_flight_time_s: 30000.0

dispersions:
  # Entry dispersion at 140 km (the paper's 5 km disk), wind-speed and density uncertainty.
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
