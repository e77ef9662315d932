# expect: sensors[0].accelerometer.bias_deg: expected a number in [0, 30] (got '45')
name: sensor_accelerometer_range
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}, accelerometer: {bias_deg: 45}}
