import numpy as np
import pytest
from hypothesis import settings

# Deterministic property tests: the same examples on every run (the standards' "same command,
# same numbers"); a failure found once is found again.
settings.register_profile("dexrobust", derandomize=True)
settings.load_profile("dexrobust")

from dexlib.figures import apply_style
from dexlib.model import hand


@pytest.fixture(autouse=True, scope="session")
def figure_style():
    """Figures are drawn with the package's text sizes, as the notebooks draw them."""
    apply_style()


@pytest.fixture(params=["planar", "3d"], scope="module")
def any_hand(request):
    return hand.load(hand.PLANAR_HAND if request.param == "planar" else hand.HAND_3D)


@pytest.fixture
def rng():
    return np.random.default_rng(20170614)
