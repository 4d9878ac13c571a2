"""Interactive tools for notebooks: the weight-tuning panel (:mod:`.panel`)."""
