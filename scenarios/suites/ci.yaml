# The default suite: small, quick scenarios that cover every renderer path.
scenarios: [wall, shadow, room_ball, room_10k]
