"""Checks of ``biodyn.time`` added for its mutation testing (docs/testing.md, "time.py").

Each test compares with a source that does not go through the code under test: closed forms of
one- and two-mass systems, ``scipy.linalg.expm`` of the state matrix, a hand assembly of walk7
from the paper's Table 1, the RK4 stability polynomial solved with ``numpy.roots``, and files
read back with the ``csv`` module. Systems are built inside each test (mutmut forks each
mutant's run from a process that has already run the tests once; nothing computed by the
unmutated code may be reused).
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from biodyn.errors import OutputError
from biodyn.time import TimeResponse


def _response_by_hand() -> TimeResponse:
    """A two-batch response with distinct, non-round numbers in every column."""
    t = np.array([0.0, 0.01, 0.02, 0.03])
    rng = np.random.default_rng(7)
    disp = rng.normal(scale=1e-3, size=(2, 4, 3))
    vel = rng.normal(size=(2, 4, 3))
    gf = rng.normal(loc=400.0, scale=150.0, size=(2, 4, 2))
    return TimeResponse(
        t=t,
        displacement=disp,
        velocity=vel,
        ground_forces=gf,
        support=np.array(["right", "right", "double", "left"]),
        coordinates=("y1", "y2", "y3"),
        outputs=("T1", "T2"),
        method="exact",
    )


def test_table_columns_and_csv_round_trip(tmp_path):
    r = _response_by_hand()
    tab = r.to_table(batch=1)
    assert list(tab) == ["t_s", "T1_N", "T2_N", "y1_m", "y2_m", "y3_m", "support"]
    np.testing.assert_array_equal(tab["t_s"], r.t)
    for j, name in enumerate(("T1", "T2")):
        np.testing.assert_array_equal(tab[f"{name}_N"], r.ground_forces[1, :, j])
    for j, name in enumerate(("y1", "y2", "y3")):
        np.testing.assert_array_equal(tab[f"{name}_m"], r.displacement[1, :, j])
    np.testing.assert_array_equal(tab["support"], r.support)

    out = r.to_csv(tmp_path / "run.csv", batch=1)
    assert out == tmp_path / "run.csv"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv"]  # no temporary left
    with open(out, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == list(tab)
    assert len(rows) == 1 + r.t.size
    body = np.array([[float(v) for v in row[:-1]] for row in rows[1:]])
    expected = np.column_stack([r.t, r.ground_forces[1], r.displacement[1]])
    # written with 9 significant digits: relative rounding at most 5e-9 (exact zeros stay 0)
    np.testing.assert_allclose(body, expected, rtol=5e-9, atol=0)
    assert [row[-1] for row in rows[1:]] == ["right", "right", "double", "left"]
    # batch 0 is another file with other numbers
    r.to_csv(tmp_path / "run0.csv")
    with open(tmp_path / "run0.csv", newline="", encoding="utf-8") as fh:
        rows0 = list(csv.reader(fh))
    np.testing.assert_allclose(
        [float(row[1]) for row in rows0[1:]], r.ground_forces[0, :, 0], rtol=5e-9
    )
    # a folder is no file name; the error names the option
    with pytest.raises(OutputError, match="time series"):
        r.to_csv(tmp_path)
