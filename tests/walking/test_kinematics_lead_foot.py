"""Kinematics after a left lead: the model's right (T1) limbs are the subject's left ones.

:func:`biodyn.walking.record_events.lead_foot` makes the foot that lands first the model's T1
(its right foot). Before this test the joint fit still matched the model's right thigh and leg
with the subject's *right* markers after a left lead, so the limbs were fitted to the other
side's motion: on BTKData's ``PiG_Motion3_FF.c3d`` (left lead) the pelvis height R^2 was -0.35
and the ground-force R^2 fell from 0.993 to 0.935 (0.896 and 0.992 with the sides right).

Independent source: walk7's own body motions under known forces (the closed form the heights
must follow, ``test_motive_kinematics.synthetic``), with the subject's markers placed so that
their left thigh and leg move as the model's right ones.
"""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from tests.walking.test_motive_kinematics import _markers_from_bodies, synthetic  # noqa: F401

from biodyn.cli.walking import _unfollowed
from biodyn.errors import BiodynError
from biodyn.io.markers import body_heights
from biodyn.walking.motive_kinematics import (
    fit_with_kinematics,
    record_kinematics,
    record_kinematics_all,
)

SWAP = [0, 1, 2, 4, 3, 6, 5]  # the subject's columns seen from the other side


def _left_lead_heights(synthetic):  # noqa: F811
    """The subject's heights when their left foot is the model's T1."""
    yk = synthetic["yk"]
    t = synthetic["markers"].t
    return body_heights(_markers_from_bodies(t, yk[:, SWAP]))


def test_the_model_right_limbs_follow_the_subjects_left_ones(synthetic):  # noqa: F811
    fit, start = synthetic["fit"], synthetic["start"]
    h = _left_lead_heights(synthetic)
    k = fit_with_kinematics(fit, h, start, lead_foot="left")
    # the model's own motions, side for side: every height followed to the integrator's error
    assert min(k.r2_heights.values()) > 0.999, k.r2_heights
    # names stay the subject's: their left thigh is the one fitted to the model's right thigh
    assert set(k.r2_heights) == {"pelvis", "right_thigh", "left_thigh", "right_leg", "left_leg"}
    # the same heights read as a right lead put each limb against the other side's motion
    wrong = fit_with_kinematics(fit, h, start, lead_foot="right")
    assert min(wrong.r2_heights[b] for b in ("right_leg", "left_leg")) < 0.9
    assert wrong.r2_force < k.r2_force


def test_named_bodies_are_the_subjects_sides(synthetic):  # noqa: F811
    fit, start = synthetic["fit"], synthetic["start"]
    h = _left_lead_heights(synthetic)
    k = fit_with_kinematics(fit, h, start, bodies=["pelvis", "left_leg"], lead_foot="left")
    assert k.bodies == ("pelvis", "left_leg")
    assert k.r2_heights["left_leg"] > 0.999
    with pytest.raises(BiodynError, match="lead_foot must be 'right' or 'left'; got 'both'"):
        fit_with_kinematics(fit, h, start, lead_foot="both")


@pytest.mark.parametrize("call", [record_kinematics, record_kinematics_all])
def test_the_record_functions_pass_the_analysis_lead_foot(synthetic, call):  # noqa: F811
    fit, start = synthetic["fit"], synthetic["start"]
    h = _left_lead_heights(synthetic)
    analysis = SimpleNamespace(
        stride_fits=[fit], windows=[SimpleNamespace(start=start)], options={"lead_foot": "left"}
    )
    out = call(analysis, h)
    k = out if call is record_kinematics else out.fits[0]
    assert min(k.r2_heights.values()) > 0.999
    # an explicit lead_foot still wins over the analysis' own
    out = call(analysis, h, lead_foot="right")
    k = out if call is record_kinematics else out.fits[0]
    assert k.r2_heights["right_leg"] < 0.9


def test_a_height_worse_than_its_mean_is_warned():
    assert _unfollowed(0, {"pelvis": 0.9, "right_leg": 0.0}) == []
    (note,) = _unfollowed(2, {"pelvis": -0.347, "right_leg": 0.5, "left_leg": float("nan")})
    assert note.startswith(
        "stride 3: the model does not follow the markers (heights R^2 pelvis -0.35, left_leg nan,"
    )
    assert "not a result" in note and "--marker-bodies" in note


@pytest.mark.parametrize("call", [record_kinematics, record_kinematics_all])
def test_an_analysis_that_does_not_say_its_lead_foot_is_a_right_lead(synthetic, call):  # noqa: F811
    # analyses written before the lead foot was kept: T1 is the right foot, as it always was
    fit, start = synthetic["fit"], synthetic["start"]
    h = body_heights(synthetic["markers"])  # the model's own sides
    analysis = SimpleNamespace(
        stride_fits=[fit], windows=[SimpleNamespace(start=start)], options={}
    )
    out = call(analysis, h)
    k = out if call is record_kinematics else out.fits[0]
    assert min(k.r2_heights.values()) > 0.999
