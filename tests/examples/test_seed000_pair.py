"""Seed 000 claims that our four-DOF herringbone pair reproduces (validation marker: ~10 s)."""

import numpy as np
import pytest

from gearbox_mbs.catalog.gearboxes.seed000_pair import DAMPING_CASES, WEAR_CASES, parameters
from models.studies.seed000_common import frc_case

pytestmark = pytest.mark.validation


def test_constant_backlash_multivalued_interval_near_the_seeds():
    c = frc_case(parameters(), max_domega=0.005)
    primary = [iv for iv in c["multivalued"] if iv[1] > 0.6]
    assert len(primary) == 1
    lo, hi = primary[0]
    # seed: 0.78–0.86. Band ±0.03 [Ω]: the seed's interval is read off a plot, and the meaning of F₁ and
    # f_l is open (validation/seed000_pair.md); the open mass ratio, segment stiffness (2…50) and load
    # path move the interval ends by < 0.003 only (in-phase halves: the in-phase mode dominates)
    assert abs(lo - 0.78) < 0.03 and abs(hi - 0.86) < 0.03


def test_multivalued_interval_widens_with_wear_and_narrows_with_damping():
    w = [frc_case(parameters(wear=x), max_domega=0.01)["primary_width"] for x in WEAR_CASES]
    assert np.all(np.diff(w) > 0)  # seed: "widens ... to broader ranges" with W
    d = [frc_case(parameters(xi=x), max_domega=0.01)["primary_width"] for x in DAMPING_CASES]
    assert np.all(np.diff(d) < 0)  # seed: damping "narrows multi-valued regions"
