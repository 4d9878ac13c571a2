"""The report: verdict rules (:mod:`.verdicts`), the claims and REPRODUCTION.md
(:mod:`.reproduction`), and number formatting stable under nbval (:mod:`.fmt`)."""
