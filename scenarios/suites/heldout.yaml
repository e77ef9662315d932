# Held out: scenes on which no default was chosen, reported apart from the ci suite (kinsim run --suite heldout).
# table_wave_low, black_chair_high: seed 002's skin histogram was tuned on skin_tune_* only.
# fold_arms: the non-rigid tracker was developed on fold_arms_ci and tuned on fold_arms_tune, never run on it before its figures.
scenarios: [heldout_study, fold_arms, table_wave_low, black_chair_high]
