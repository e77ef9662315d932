# The default suite (kinsim run, kinsim regress in CI): every scored task, a few minutes on 2 cores.
scenarios: [wall, shadow, walls, walls_calibrated, rig_calibrated, room_ball, triangle_planar, box_vertical, door_frame, actor_chair, room_10k_prescan, fold_arms_ci, move_chair_ci, person_enters_ci, sofa_wave_low_ci, skin_sofa_high_ci]
