"""Review leftovers outside the reduced models: Scenario.deviations validation, ``spectrum`` option checks,
the power-split progress bar, atomic ``.vtu`` output, ``Peak.as_dict``."""

import json
import math

import meshio
import numpy as np
import pytest

from gearbox_mbs.cli import main
from gearbox_mbs.errors import ParameterError
from gearbox_mbs.geometry.deviations import HalfDeviation
from gearbox_mbs.scenario import Scenario

DEV = HalfDeviation(gear="pinion", half="L", crowning=10e-6)


# --- Scenario.deviations -------------------------------------------------------------------------------

@pytest.mark.parametrize("value", [1.5, 3, {"gear": "pinion"}, "pinion", (DEV, 1.0), None])
def test_deviation_values_that_are_no_half_deviation_tuples_name_the_mesh(value):
    with pytest.raises(ParameterError) as err:
        Scenario(deviations={"pinion-gear": value})
    assert err.value.field == "deviations['pinion-gear']"
    msg = str(err.value)
    assert repr(value) in msg and "HalfDeviation" in msg and "\n" not in msg


@pytest.mark.parametrize("value", [2.0, [("pinion-gear", (DEV,))], "pinion-gear"])
def test_deviations_must_be_a_mapping(value):
    with pytest.raises(ParameterError, match=r"^deviations = .* must be a mapping mesh name"):
        Scenario(deviations=value)


def test_deviation_keys_must_be_mesh_names():
    with pytest.raises(ParameterError, match=r"^deviations\[1\] = "):
        Scenario(deviations={1: 2.0})


def test_deviation_iterables_are_stored_as_tuples_without_losing_entries():
    # a generator must not be consumed by the type check (the stored tuple would be empty)
    sc = Scenario(deviations={"a": DEV, "b": [DEV, DEV], "c": (d for d in (DEV, DEV, DEV))})
    assert sc.deviations == {"a": (DEV,), "b": (DEV, DEV), "c": (DEV, DEV, DEV)}
