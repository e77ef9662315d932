# Held out: scenes on which no default was chosen, reported apart from the ci suite (kinsim run --suite heldout).
# fold_arms: the non-rigid tracker was developed on fold_arms_ci and tuned on fold_arms_tune, never run on it before its figures.
scenarios: [heldout_study, fold_arms]
