# expect: sensors[0].pose_error.rotation_deg: expected a number in [0, 180] (got '-1')
name: sensor_pose_error_range
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}, pose_error: {rotation_deg: -1}}
