"""``python -m dexlib.figures``: Figs. 1-4, drawn from code and models alone."""
from .plots import main

main()
