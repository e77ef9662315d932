# expect: sensors[0].motion: a sensor moves by keyframes
name: sensor_motion_ballistic
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}, motion: {ballistic: {velocity: [0, 0, 1]}}}
