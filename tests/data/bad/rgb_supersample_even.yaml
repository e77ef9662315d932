# expect: sensors[0].params.rgb_supersample: expected an odd number of samples per pixel (1, 3 or 5) (got '2')
name: rgb_supersample_even
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}, params: {rgb_supersample: 2}}
