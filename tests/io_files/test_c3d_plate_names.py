"""Choosing a platform by name: exact labels before case-folded ones, and a name two platforms
answer to refused (a file with a Vicon ``Fz1`` and a Kistler ``fz1`` took the last silently)."""

from __future__ import annotations

from pathlib import Path

import pytest

from biodyn.errors import DataFileError
from biodyn.io.c3d import _choose

P = Path("trial.c3d")


def _plates(*channels, labels=None):
    labels = labels or [""] * len(channels)
    return [
        {"number": i + 1, "label": lab, "channel_labels": list(ch)}
        for i, (ch, lab) in enumerate(zip(channels, labels, strict=True))
    ]


def test_exact_channel_label_wins_over_a_case_folded_one():
    plates = _plates(["Fx1", "Fy1", "Fz1"], ["fx12", "fx34", "fz1"])
    assert _choose(P, plates, [], "Fz1") == [1]
    assert _choose(P, plates, [], "fz1") == [2]


def test_a_name_two_platforms_answer_to_is_refused_with_their_numbers():
    plates = _plates(["Fx1", "FZ1"], ["fx1", "fz1"])  # neither is exactly "Fz1"
    with pytest.raises(
        DataFileError, match=r"'Fz1' names platforms 1 and 2; choose one by its number"
    ):
        _choose(P, plates, [], "Fz1")
    plates = _plates(["Fz"], ["Fz"], labels=["Left", "Left"])
    with pytest.raises(DataFileError, match=r"'Left' names platforms 1 and 2"):
        _choose(P, plates, [], "Left")


def test_numbers_labels_and_lists_still_choose_as_before():
    plates = _plates(["Fz1"], ["Fz2"], ["Fz3"], labels=["", "Right", ""])
    assert _choose(P, plates, [], "3,1") == [3, 1]
    assert _choose(P, plates, [], "Right") == [2]
    assert _choose(P, plates, [], "fz3") == [3]
    with pytest.raises(DataFileError, match="no force platform 4; platforms are numbered from 1"):
        _choose(P, plates, [], "4")
    with pytest.raises(DataFileError, match="platform 1 is named twice"):
        _choose(P, plates, [], "1,Fz1")
