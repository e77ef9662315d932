# expect: sensors[0].params.fx: expected a positive number (got '-580')
name: sensor_param
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}, params: {fx: -580}}
