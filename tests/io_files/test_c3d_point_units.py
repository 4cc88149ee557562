"""The point unit both platform rules (centre of pressure, foot markers) read: one table."""

from __future__ import annotations

import pytest

from biodyn.io.c3d_feet import _points_to_mm


@pytest.mark.parametrize(
    ("units", "mm"),
    [(["mm"], 1.0), (["cm"], 10.0), ([" M "], 1000.0), ([], 1.0), (None, 1.0), (["inch"], 1.0)],
)
def test_points_to_mm(units, mm):
    params = {"POINT": {} if units is None else {"UNITS": {"value": units}}}
    assert _points_to_mm(params) == mm
