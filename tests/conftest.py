import numpy as np
import pytest

from dexlib import hand


@pytest.fixture(params=["planar", "3d"], scope="module")
def any_hand(request):
    return hand.load(hand.PLANAR_HAND if request.param == "planar" else hand.HAND_3D)


@pytest.fixture
def rng():
    return np.random.default_rng(20170614)
