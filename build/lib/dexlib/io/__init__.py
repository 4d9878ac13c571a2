"""Files: atomic writes (:mod:`.atomic`) and the package's artifacts (:mod:`.artifacts`)."""
