"""The tree: where the models, the designed controllers, the figure data, the runs, the atlas
and the report live.  The only module that knows these paths; everything else asks here."""
from __future__ import annotations

from pathlib import Path

#: Repository root (where ``models/`` and ``figures/`` live) when dexlib is installed editable.
ROOT = Path(__file__).resolve().parent.parent
#: MuJoCo models of the two hands (``planar_hand.xml``, ``hand3d.xml``).
MODELS = ROOT / "models"
#: Designed systems: ``plant_2d.npz``, ``K_2d.npz`` and their ``.mat`` twins.
CONTROLLERS = MODELS / "controllers"
#: Paper figures, ``figNN_<what>.png`` and ``.pdf``.
FIGURES = ROOT / "figures"
#: Every number a figure or a table is drawn from (CSV).
DATA = FIGURES / "data"
#: One CSV per saved closed-loop run.
RUNS = DATA / "runs"
#: The robustness atlas's store (Parquet, one file per section).
ATLAS = DATA / "atlas"
#: The generated report, and the README whose headline it keeps.
REPORT = ROOT / "REPRODUCTION.md"
README = ROOT / "README.md"
