# Everything bundled, the ten-Kinect room included.
scenarios: [wall, shadow, walls, room_ball, room_10k]
