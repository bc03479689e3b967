"""Shared test set-up: headless plotting; the seed 002/003 pair as a fixture. The package is imported as
installed (nothing here puts the checkout on sys.path; only ``tests/examples`` reaches ``models/``)."""

import os

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def seed002_pair():
    """The seed 002/003 herringbone pair (``gearbox_mbs/catalog/gearboxes/seed002_gears.py``: 25/32, m_n 25 mm, β 26°)."""
    from gearbox_mbs.catalog.gearboxes.seed002_gears import gear_pair
    return gear_pair()
