# Held out: scenes on which no default was chosen, reported apart from the ci suite (kinsim run --suite heldout).
scenarios: [heldout_study]
