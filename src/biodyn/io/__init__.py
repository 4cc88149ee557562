"""Reading measured data files."""

from biodyn.io import c3d, c3d_analog, c3d_feet, c3d_heels, columns, markers  # noqa: F401  (reachable as biodyn.io.c3d, ...)
from biodyn.io.curves import APPARENT_MASS, Curve, MeasuredCurves, read_curves, write_curves
from biodyn.io.grf import GroundForceRecord, read_grf

__all__ = [
    "APPARENT_MASS",
    "Curve",
    "GroundForceRecord",
    "MeasuredCurves",
    "read_curves",
    "read_grf",
    "write_curves",
]
