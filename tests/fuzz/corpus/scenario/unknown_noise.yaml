# expect: sensors[0].noise: unknown noise model (known: ideal, statistical, speckle) (got 'perlin')
name: unknown_noise
sensors:
  - {name: k0, noise: perlin, pose: {position: [0, 0, 1]}}
