"""Guards of ``biodyn.io.columns`` (issue 24: mutation score of the record readers).

Each test compares with a source that does not share the code under test: numbers whose printed
decimals are counted by hand, hand-written tables whose cells and line numbers are known, the
closed-form least-squares line through three stamps, and the rules of docs/records.md and of the
module's own docstring (columns from 1 or by name, whatever the case; OpenSim's names).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from biodyn.errors import DataFileError
from biodyn.io import columns as C

P = Path("rec.csv")


# -- printed precision and the uniform-sampling rule ------------------------------------------


@pytest.mark.parametrize(
    "cell, d",
    [
        ("0.000078", 6),
        ("7.8125e-05", 9),  # 4 decimals of the mantissa + 5 of the exponent
        ("7.8125E-05", 9),
        (" 0.25 ", 2),
        ("12", 0),
        ("1.5e+2", 0),  # 150: no decimal left (never negative)
        ("1.25e1", 1),
        ("3e-3", 3),
    ],
)
def test_printed_decimals_counted_by_hand(cell, d):
    assert C.printed_decimals(cell) == d


def test_uniform_tolerance_closed_form():
    h = 0.01
    # one unit of the printing (1.01 units, the margin of the rule) when it is at most h / 10
    assert C.uniform_tolerance(h, 1e-4) == pytest.approx(1.01e-4, rel=1e-12)
    assert C.uniform_tolerance(h, 1e-3) == pytest.approx(1.01e-3, rel=1e-12)  # exactly h / 10
    # a coarser printing tells nothing: the relative rule alone, 1e-3 h
    assert C.uniform_tolerance(h, 2e-3) == pytest.approx(1e-5, rel=1e-12)
    assert C.uniform_tolerance(h, 2e-3, rtol=0.1) == pytest.approx(1e-3, rel=1e-12)
    # never below the relative rule, even for a fine printing
    assert C.uniform_tolerance(h, 1e-9) == pytest.approx(1e-5, rel=1e-12)
    assert C.UNIFORM_RTOL == 1e-3


def test_uneven_sampling_boundary_and_message():
    h = 0.01
    # times printed to 1e-4 s: intervals may depart by 1.01e-4 s
    ok = np.array([h, h + 1.0e-4, h - 1.0e-4, h])
    assert C.uneven_sampling(ok, h, 1e-4) is None
    bad = np.array([h, h + 1.05e-4, h])
    msg = C.uneven_sampling(bad, h, 1e-4)
    assert msg == (
        "samples are not uniformly spaced (intervals 0.01 to 0.010105 s for 0.01 s, beyond "
        "the time column's printed precision of 0.0001 s)"
    )
    # a short interval counts as much as a long one
    assert C.uneven_sampling(np.array([h, h - 1.05e-4]), h, 1e-4) is not None
    assert C.uneven_sampling(np.array([], dtype=float), h, 1e-4) is None
    # the relative rule is passed on
    assert C.uneven_sampling(bad, h, 1e-2, rtol=0.02) is None
    assert C.uneven_sampling(bad, h, 1e-2, rtol=0.005) is not None


def test_worst_interval_by_hand():
    h = 1.0
    assert C.worst_interval(np.array([1.0, 1.2, 0.7, 1.1]), h) == 2  # |0.7 - 1| is the largest
    assert C.worst_interval(np.array([1.0, 1.4, 0.7]), h) == 1


# -- the stamp clock ---------------------------------------------------------------------------


def test_stamp_clock_is_the_least_squares_line_by_hand():
    # three stamps k = 0, 1, 2: the least-squares line has slope (t2 - t0) / 2 and passes
    # through the mean (closed form); residuals e, -2e, e with e = (t0 - 2 t1 + t2) / 6
    t = np.array([10.0, 10.0 + 0.98, 10.0 + 2.0])
    t0, h, dev = C.stamp_clock(t)
    assert h == pytest.approx(1.0, rel=1e-12)
    assert t0 == pytest.approx(t.mean() - h * 1.0, rel=1e-12)
    e = (t[0] - 2 * t[1] + t[2]) / 6
    assert dev == pytest.approx(2 * abs(e), rel=1e-9)
    assert all(isinstance(x, float) for x in (t0, h, dev))


def test_stamp_clock_limits():
    assert C.stamp_clock(np.array([0.0, 1.0])) is None  # two stamps are always a line
    assert C.stamp_clock(np.array([0.0])) is None
    assert C.stamp_clock(np.array([0.0, 1.0, 2.0])) == pytest.approx((0.0, 1.0, 0.0), abs=1e-12)
    # decreasing stamps are no clock
    assert C.stamp_clock(np.array([2.0, 1.0, 0.0])) is None
    # middle stamp late by d: residuals -d/3, 2d/3, -d/3 (closed form); d = 0.36 h leaves
    # 0.24 h, within a quarter step, d = 0.39 h leaves 0.26 h, beyond
    assert C.stamp_clock(np.array([0.0, 1.36, 2.0]))[2] == pytest.approx(0.24, rel=1e-9)
    assert C.stamp_clock(np.array([0.0, 1.39, 2.0])) is None
    # a dropped sample among many: half a step either side of the clock (docstring)
    t = np.concatenate([np.arange(50.0), np.arange(51.0, 101.0)])
    assert C.stamp_clock(t) is None
    assert C.JITTER_STEPS == 0.25


# -- cells, delimiters, headers ------------------------------------------------------------------


def test_split_cells():
    assert C.split_cells("  1  2\t3 ", None) == ["1", "2", "3"]
    assert C.split_cells(" 1 , 2 ,3", ",") == ["1", "2", "3"]
    assert C.split_cells("1;;3", ";") == ["1", "", "3"]


def test_is_number():
    assert C.is_number("1e-3") and C.is_number(" -2.5 ") and C.is_number("nan")
    assert not C.is_number("fz") and not C.is_number("")


@pytest.mark.parametrize("d", [",", ";", "\t"])
def test_delimiter_found_after_a_preamble(d):
    lines = ["Devices", "1000", ""] + [d.join(["0.1", "2", "3"])] * 6
    assert C.guess_delimiter(lines) == d


def test_delimiter_needs_six_tenths_of_the_lines():
    data = ["0.1,2,3"]
    # 6 of 10 non-empty lines hold the comma (and all of the second half): comma
    assert C.guess_delimiter(["x"] * 4 + data * 6) == ","
    # 5 of 10: not enough
    assert C.guess_delimiter(["x"] * 5 + data * 5) is None
    # empty lines do not count
    assert C.guess_delimiter(["x"] * 4 + [""] * 9 + data * 6) == ","
    # one line of the second half without it: whitespace
    assert C.guess_delimiter(data * 9 + ["1 2 3"]) is None
    assert C.guess_delimiter([]) is None
    assert C.guess_delimiter(["1 2 3"] * 4) is None


def test_delimiter_judged_on_the_first_sixty_lines():
    # the 61st line onwards is not looked at: a last line without commas after 60 that have
    # them changes nothing, and 60 whitespace lines then commas are whitespace
    assert C.guess_delimiter(["0.1,2,3"] * 60 + ["1 2 3"]) == ","
    assert C.guess_delimiter(["1 2 3"] * 60 + ["0.1,2,3"] * 60) is None


def test_read_table_header_units_row_and_line_numbers():
    text = "Devices\n1000 Hz\ntime,Fx,Fz\ns,N,N\n\n0.0,1.5,700\n0.001,1.25,710\n"
    tab = C.read_table(P, text)
    assert tab.kind == "text"
    assert tab.delimiter == ","
    assert tab.names == ["time", "Fx", "Fz"]
    assert tab.rows == [(6, ["0.0", "1.5", "700"]), (7, ["0.001", "1.25", "710"])]


def test_read_table_without_header():
    tab = C.read_table(P, "0 1 2\n1 3 4\n")
    assert tab.names is None
    assert tab.delimiter is None
    assert tab.rows == [(1, ["0", "1", "2"]), (2, ["1", "3", "4"])]


def test_read_table_given_delimiter():
    tab = C.read_table(P, "a;b\n1;2\n3;4\n", delimiter=";")
    assert tab.delimiter == ";" and tab.names == ["a", "b"]
    assert tab.rows == [(2, ["1", "2"]), (3, ["3", "4"])]
    # a delimiter that is not there: one cell per line, no data row found
    tab = C.read_table(P, "1 2\n3 4\n", delimiter=",")
    assert tab.rows == [(1, ["1 2"]), (2, ["3 4"])] and tab.names is None


def _mot(sep: str, endheader: str = "endheader") -> str:
    head = ["subject01_walk1_grf.mot", "version=1", "nRows=2", "nColumns=3", "inDegrees=yes"]
    names = sep.join(["time", "ground_force_vx", "ground_force_vy"])
    data = [sep.join(["0.0", "1.5", "700"]), sep.join(["0.001", "2.5", "710"])]
    return "\n".join([*head, endheader, names, *data]) + "\n"


def test_opensim_tab_file():
    tab = C.read_table(P, _mot("\t"))
    assert tab.kind == "opensim"
    assert tab.delimiter == "\t"
    assert tab.names == ["time", "ground_force_vx", "ground_force_vy"]
    # line numbers of the file: six header lines, the names on line 7
    assert tab.rows == [(8, ["0.0", "1.5", "700"]), (9, ["0.001", "2.5", "710"])]


def test_opensim_space_file_and_endheader_spelling():
    tab = C.read_table(P, _mot("   ", "  EndHeader  "))
    assert tab.kind == "opensim"
    assert tab.delimiter is None
    assert tab.names == ["time", "ground_force_vx", "ground_force_vy"]
    assert tab.rows[0] == (8, ["0.0", "1.5", "700"])


def test_opensim_comma_file_read_as_whitespace():
    # an OpenSim body is tab- or space-separated: a comma found there is not the separator
    text = _mot(" ").replace("time ground", "time,x ground")
    tab = C.read_table(P, text.replace("0.0 1.5", "0.0,5 1.5"))
    assert tab.kind == "opensim" and tab.delimiter is None


def test_endheader_only_in_the_first_200_lines():
    text = "\n".join(["# note"] * 200 + ["endheader", "t f", "0 1", "1 2"]) + "\n"
    assert C.read_table(P, text).kind == "text"
    text = "\n".join(["# note"] * 199 + ["endheader", "t f", "0 1", "1 2"]) + "\n"
    tab = C.read_table(P, text)
    assert tab.kind == "opensim" and tab.names == ["t", "f"]
    assert tab.rows == [(202, ["0", "1"]), (203, ["1", "2"])]


def test_header_rules():
    rows = [(1, ["t", "fz"]), (2, ["0", "1"])]
    assert C._header(rows) == (["t", "fz"], [(2, ["0", "1"])])
    # a units row under the names is skipped
    rows = [(1, ["t", "fz"]), (2, ["s", "N"]), (3, ["0", "1"])]
    assert C._header(rows) == (["t", "fz"], [(3, ["0", "1"])])
    # a lone units-looking row is the names
    rows = [(1, ["s", "N"]), (2, ["0", "1"])]
    assert C._header(rows)[0] == ["s", "N"]
    # a names row that is not all units stays
    rows = [(1, ["t", "fz"]), (2, ["s", "left"]), (3, ["0", "1"])]
    assert C._header(rows)[0] == ["s", "left"]
    # one-cell preamble lines are not names
    rows = [(1, ["Devices"]), (2, ["0", "1"])]
    assert C._header(rows) == (None, [(2, ["0", "1"])])
    # a row with one number among three cells is not data; two numbers of three are
    rows = [(1, ["a", "b", "c"]), (2, ["1", "x", "y"]), (3, ["1", "2", "y"])]
    assert C._header(rows) == (["1", "x", "y"], [(3, ["1", "2", "y"])])
    # empty cells do not count against a data row
    rows = [(1, ["a", "b", "c", "d"]), (2, ["1", "2", "", ""])]
    assert C._header(rows)[1] == [(2, ["1", "2", "", ""])]
    # data from the first row: no names, every row kept
    rows = [(1, ["0", "1"]), (2, ["t", "fz"])]
    assert C._header(rows) == (None, rows)
    # no data row at all
    rows = [(1, ["a", "b"]), (2, ["c", "d"])]
    assert C._header(rows) == (None, rows)
    # one number per row is never data
    rows = [(1, ["a"]), (2, ["1"])]
    assert C._header(rows) == (None, rows)


def test_header_looks_at_the_first_200_rows():
    rows = [(i + 1, ["a", "b"]) for i in range(200)] + [(201, ["0", "1"])]
    assert C._header(rows) == (None, rows)
    rows = [(i + 1, ["a", "b"]) for i in range(199)] + [(200, ["0", "1"])]
    assert C._header(rows) == (["a", "b"], [(200, ["0", "1"])])


# -- columns by number and by name -----------------------------------------------------------------

NAMES = ["time", "Fx", "Fz", "ground_force_vy"]


@pytest.mark.parametrize(
    "spec, idx",
    [(1, 0), (3, 2), ("2", 1), (" 4 ", 3), ("+3", 2), ("fz", 2), (" FZ ", 2), ("Time", 0)],
)
def test_column_by_number_or_name(spec, idx):
    assert C.column_index(spec, NAMES, "--force-column", P) == idx


def test_column_number_without_names():
    assert C.column_index(2, None, "--force-column", P) == 1
    assert C.column_index("2", None, "--force-column", P) == 1


@pytest.mark.parametrize("spec", [0, -1, "0", "-2"])
def test_column_numbers_below_one_refused(spec):
    with pytest.raises(DataFileError) as exc:
        C.column_index(spec, NAMES, "--time-column", P)
    n = int(str(spec))
    assert str(exc.value) == (
        f"--time-column = {n}: columns are 1-based, counted from 1 as on the command line "
        "(--time-column 1 is the first column); give 1 or more"
    )


@pytest.mark.parametrize("spec", [True, False, "", "  ", 2.0, None])
def test_column_spec_of_the_wrong_kind(spec):
    with pytest.raises(DataFileError) as exc:
        C.column_index(spec, NAMES, "--force-column", P)
    assert str(exc.value) == (
        f"--force-column must be a column number counted from 1 or a name; got {spec!r}"
    )


def test_column_name_without_a_header_row():
    with pytest.raises(DataFileError) as exc:
        C.column_index("fz", None, "--force-column", P)
    assert str(exc.value) == (
        "rec.csv: --force-column 'fz' is a name but the file has no header row of names; "
        "give the column's number (counted from 1)"
    )


def test_unknown_column_name_lists_the_names():
    with pytest.raises(DataFileError) as exc:
        C.column_index("fy", NAMES, "--force-column", P)
    assert str(exc.value) == (
        "rec.csv: no column named 'fy' (--force-column); the file's columns: "
        "time, Fx, Fz, ground_force_vy"
    )


def test_unknown_column_name_lists_forty_names():
    names = [f"c{i}" for i in range(41)]
    with pytest.raises(DataFileError) as exc:
        C.column_index("z", names, "--channel", P)
    assert str(exc.value).endswith(", ".join(names[:40]) + " ...")
    with pytest.raises(DataFileError) as exc:
        C.column_index("z", names[:40], "--channel", P)
    assert str(exc.value).endswith(", ".join(names[:40]))


def test_first_of_two_equal_names():
    assert C.column_index("fz", ["t", "Fz", "FZ"], "--force-column", P) == 1


# -- OpenSim's vertical force columns --------------------------------------------------------------


def test_opensim_vertical_names():
    # the OpenSim example gait data: ground_force_vy right, 1_ground_force_vy left
    names = ["time", "ground_force_vx", "ground_force_vy", "1_ground_force_vy"]
    assert C.opensim_vertical(names) == ("ground_force_vy", "1_ground_force_vy")
    assert C.opensim_vertical(["time", "Ground_Force_R_vy", " ground_force_l_vy"]) == (
        "Ground_Force_R_vy",
        " ground_force_l_vy",
    )
    assert C.opensim_vertical(["R_ground_force_vy", "L_ground_force_vy"]) == (
        "R_ground_force_vy",
        "L_ground_force_vy",
    )
    assert C.opensim_vertical(["right_ground_force_vy", "left_ground_force_vy"]) == (
        "right_ground_force_vy",
        "left_ground_force_vy",
    )
    assert C.opensim_vertical(["time", "fz"]) == (None, None)
    assert C.opensim_vertical(None) == (None, None)
    assert C.opensim_vertical([]) == (None, None)


def test_opensim_vertical_prefers_the_plain_names():
    names = ["r_ground_force_vy", "ground_force_vy", "l_ground_force_vy", "1_ground_force_vy"]
    assert C.opensim_vertical(names) == ("ground_force_vy", "1_ground_force_vy")


# -- edges found by the first mutation run -----------------------------------------------------------


def test_uniform_at_exactly_the_tolerance():
    # "anything beyond max(10^-d, rtol h) is uneven": an interval exactly at it is uniform
    # (h = 1, rtol = 0.5, a printing too coarse to count: the tolerance is 0.5, exact in binary)
    assert C.uniform_tolerance(1.0, 1.0, rtol=0.5) == 0.5
    assert C.uneven_sampling(np.array([1.0, 1.5, 0.5]), 1.0, 1.0, rtol=0.5) is None
    assert C.uneven_sampling(np.array([1.0, 1.5 + 2**-20]), 1.0, 1.0, rtol=0.5) is not None


def test_opensim_tab_file_with_commas_in_its_cells_stays_tab_separated():
    # docs/records.md: an OpenSim body is tab- or space-separated; a column whose cells hold
    # commas (a decimal comma, a note) does not make it comma-separated
    text = "grf.mot\nendheader\ntime\tfz\tnote\n0.0\t1.5\t1,5\n0.01\t2.5\t2,5\n"
    tab = C.read_table(P, text)
    assert tab.kind == "opensim" and tab.delimiter == "\t"
    assert tab.names == ["time", "fz", "note"]
    assert tab.rows == [(4, ["0.0", "1.5", "1,5"]), (5, ["0.01", "2.5", "2,5"])]
    # the same with spaces: whitespace, never the comma
    tab = C.read_table(P, text.replace("\t", "  "))
    assert tab.kind == "opensim" and tab.delimiter is None
    assert tab.rows == [(4, ["0.0", "1.5", "1,5"]), (5, ["0.01", "2.5", "2,5"])]
    assert tab.names == ["time", "fz", "note"]


def test_endheader_on_the_first_line():
    tab = C.read_table(P, "endheader\ntime\tfz\n0\t1\n0.01\t2\n")
    assert tab.kind == "opensim" and tab.names == ["time", "fz"]
    assert tab.rows == [(3, ["0", "1"]), (4, ["0.01", "2"])]


def test_half_numbers_make_a_data_row():
    # a data row: at least two numbers, and numbers in at least half of its filled cells
    rows = [
        (1, ["a", "b", "c", "d", "e"]),
        (2, ["1", "2", "a", "b", "c"]),
        (3, ["1", "2", "a", "b"]),
    ]
    assert C._header(rows) == (["1", "2", "a", "b", "c"], [(3, ["1", "2", "a", "b"])])


def test_names_row_shorter_than_the_data():
    # a two-cell names row over three-column data (a trailing unnamed column) is the names
    rows = [(1, ["t", "fz"]), (2, ["0", "1", "2"])]
    assert C._header(rows) == (["t", "fz"], [(2, ["0", "1", "2"])])


def test_a_name_that_starts_with_x_and_ends_in_digits():
    assert C.column_index("X2", ["t", "X2"], "--force-column", P) == 1
