"""Experiments over many runs: the comparison of Sec. VI (:mod:`.comparison`), the baselines'
gain search (:mod:`.baselines`), the weight-tuning sweeps (:mod:`.tuning`), the design
ensemble (:mod:`.ensemble`) and the robustness atlas (:mod:`.atlas`)."""
