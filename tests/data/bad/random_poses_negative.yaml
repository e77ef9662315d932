# expect: random_poses
name: random_poses_negative
random_poses: -3
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}}
