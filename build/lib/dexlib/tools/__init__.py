"""Maintenance tools run by ``make``: benchmarks (:mod:`.bench`), the output check
(:mod:`.outputs`), notebook cleaning (:mod:`.nbclean`) and keyframes (:mod:`.keyframes`)."""
