"""From the LFT to a controller file: the weights of Eq. (18) (:mod:`.weights`), the
generalized plant of Fig. 2 (:mod:`.plant`), and the paper's designs with their checks
(:mod:`.design`)."""
