# expect: sensors[0].accelerometer: expected 'exact' or a map {bias_deg, noise_deg}
name: sensor_accelerometer_unknown
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}, accelerometer: noisy}
