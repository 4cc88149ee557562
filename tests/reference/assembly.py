"""A second assembly of the equations of motion that shares no code with ``Model.matrices``.

Used as the independent source of the reference tests (``tests/reference/test_*.py``). What it
takes from a :class:`biodyn.model.Model` is only the *data* (the component objects: fixed
masses, lengths, static angles, which points an element joins, which parameters it uses); every
kinematic and energetic quantity is derived here again, from the paper's Appendix B (eqs 20-33):

* every parameter is a sympy symbol: stiffnesses, dampings, Maxwell-arm ratios and the point
  masses named by a parameter (``mass = "m_b"`` in the model file), so the matrices of a
  parameter vector take *all* their parameter values from that vector (the package keeps the
  default set's mass in ``PointMass.mass``; the reference never reads it for such a mass);

* positions of all points by exact (nonlinear) planar geometry in sympy: a segment's point at
  fraction ``s`` is ``root + s L (cos(phi0 + theta), sin(phi0 + theta))``, recursively from the
  point its proximal end is hinged to;
* kinetic energy (eq 23), potential energy (eq 24) and the dissipation function (eq 25) written
  with these exact positions; element deformations ``Delta`` are the change of vertical offset
  (vertical elements) or the change of the exact distance (axial elements);
* the standard linear solid (component docstring: a spring ``k`` in parallel with a Maxwell arm
  ``r k`` in series with a dashpot ``c``) gets its own generalized coordinate ``z`` (the dashpot
  stroke): ``U = 1/2 k Delta^2 + 1/2 r k (Delta - z)^2``, ``D = 1/2 c zdot^2``;
* the linearized matrices are the Hessians of ``E`` in the velocities, of ``U`` in the
  coordinates and of ``D`` in the velocities, at rest (eq 26 for small motions).

So the matrices here are over the *extended* coordinates ``[q (free), z (arms), u (bases)]``;
:func:`project_to_extended` rewrites the package's partitioned :class:`Matrices` in the same
form for an entry-by-entry comparison. :func:`frequency_response` and :func:`state_space`
evaluate the reference matrices (own solve, own output rows, eq 33 sole forces).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from biodyn.model import Base, PointMass, Segment, Slider, StandardLinearSolid
from biodyn.model.model import Model

__all__ = [
    "Reference",
    "frequency_response",
    "low_frequency_series",
    "low_frequency_terms",
    "make_model",
    "project_to_extended",
    "reference",
    "state_space",
    "static_position",
]

_ALIASES = {"proximal": 0.0, "distal": 1.0, "middle": 0.5}
_DPS = 30  # digits of every number of the derivation: its own rounding is ~1e-30, not 1e-16


def _num(x: float) -> sp.Float:
    """A model-data number as a 30-digit sympy Float (the binary double, exactly)."""
    return sp.Float(x, _DPS)


@dataclass(frozen=True)
class Reference:
    """Linearized matrices over ``[q, z, u]`` and output/force rows, for one parameter set.

    ``n`` free coordinates, ``na`` arm strokes, ``nb`` bases. ``out`` (n_out, n + na + nb) gives
    the vertical displacement of each model output; ``force_row`` (nb... ) the stiffness and
    damping rows of the generalized force on the base coordinates (eq 33: the force the plate
    exerts on the body is ``dU/du + dD/du_dot``). ``total_mass``: the sum of the body masses
    of this parameter vector (parameter masses included).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    n: int
    na: int
    nb: int
    out: np.ndarray
    total_mass: float


def _position(model: Model, ref: str, coord: dict, depth: int = 0) -> sp.Matrix:
    """Exact position of a point reference as a sympy 2-vector."""
    name, _, frac = ref.partition("@")
    body = next(b for b in model.bodies if b.name == name)
    if isinstance(body, PointMass | Slider | Base):
        return sp.Matrix([_num(body.position[0]), _num(body.position[1]) + coord[body.coordinate]])
    assert isinstance(body, Segment) and depth < 50
    s = (_ALIASES[frac] if frac in _ALIASES else float(frac)) if frac else 0.0
    root = _position(model, body.proximal, coord, depth + 1)
    phi = sp.pi.evalf(_DPS) * _num(body.angle_deg) / 180 + coord[body.coordinate]
    return root + _num(s) * _num(body.length) * sp.Matrix([sp.cos(phi), sp.sin(phi)])


_CACHE: dict[tuple, tuple] = {}


def _symbolic(model: Model, active: frozenset[str] | None = None):
    """Energies of ``model`` as sympy expressions with symbolic parameters, lambdified.

    Cached by the model's *data* (bodies, elements, outputs, active elements), not by object, so
    that tests can build a fresh model each time (mutation testing must see the package's
    construction code run) while the derivation, which does not depend on that code, is done
    once per distinct model.
    """
    key = (model.bodies, model.elements, model.outputs, active)
    if key not in _CACHE:
        _CACHE[key] = _derive(model, active)
    return _CACHE[key]


def _derive(model: Model, active: frozenset[str] | None):
    free = [b.coordinate for b in model.bodies if not isinstance(b, Base)]
    bases = [b.coordinate for b in model.bodies if isinstance(b, Base)]
    sls = [
        e
        for e in model.elements
        if isinstance(e, StandardLinearSolid) and (active is None or e.name in active)
    ]
    q = sp.symbols(f"q0:{len(free)}")
    z = sp.symbols(f"z0:{len(sls)}")
    u = sp.symbols(f"u0:{len(bases)}")
    allc = (*q, *z, *u)
    dq = sp.symbols(f"dq0:{len(allc)}")
    coord = {**dict(zip(free, q, strict=True)), **dict(zip(bases, u, strict=True))}
    rest = {x: 0 for x in allc}
    vel = dict(zip(allc, dq, strict=True))

    def rate(expr):  # d/dt of an expression of the coordinates
        return sum(sp.diff(expr, x) * vel[x] for x in allc)

    symbols = {}

    def param(name):  # one positive symbol per parameter name, shared by every use
        return symbols.setdefault(name, sp.Symbol(name, positive=True))

    ke = 0
    total_mass = 0
    for b in model.bodies:
        if isinstance(b, PointMass):
            # a mass named by a parameter (``mass = "m_b"`` in the model file) is that parameter's
            # symbol: its value comes from the parameter vector, never from ``b.mass`` (which
            # holds the default set's value)
            mass = param(b.mass_parameter) if b.mass_parameter else _num(b.mass)
            total_mass += mass
            ke += sp.Rational(1, 2) * mass * vel[coord[b.coordinate]] ** 2
        elif isinstance(b, Segment):
            total_mass += _num(b.mass)
            p = _position(model, f"{b.name}@{b.com_fraction}", coord)
            v = sp.Matrix([rate(p[0]), rate(p[1])])
            length = _num(b.length)
            inertia = _num(b.inertia) if b.inertia is not None else _num(b.mass) * length**2 / 12
            ke += sp.Rational(1, 2) * _num(b.mass) * (v.T * v)[0]
            ke += sp.Rational(1, 2) * inertia * vel[coord[b.coordinate]] ** 2
    pe = 0
    diss = 0
    zi = 0
    for e in model.elements:
        if active is not None and e.name not in active:
            continue  # a lifted foot: the element carries no force
        p0 = _position(model, e.between[0], coord)
        p1 = _position(model, e.between[1], coord)
        if e.direction == "vertical":
            gap = p1[1] - p0[1]
        else:
            gap = sp.sqrt((p1[0] - p0[0]) ** 2 + (p1[1] - p0[1]) ** 2)
        delta = gap - gap.subs(rest)
        k = param(e.stiffness)
        c = param(e.damping)
        pe += sp.Rational(1, 2) * k * delta**2
        if isinstance(e, StandardLinearSolid):
            r = param(e.ratio)
            pe += sp.Rational(1, 2) * r * k * (delta - z[zi]) ** 2
            diss += sp.Rational(1, 2) * c * vel[z[zi]] ** 2
            zi += 1
        else:
            diss += sp.Rational(1, 2) * c * rate(delta) ** 2
    m_sym = sp.hessian(ke, dq).subs(rest)
    k_sym = sp.hessian(pe, allc).subs(rest)
    c_sym = sp.hessian(diss, dq).subs(rest)
    out_rows = []
    for o in model.outputs:
        y = _position(model, o.point, coord)[1]
        out_rows.append([sp.diff(y, x).subs(rest) for x in allc])
    names = sorted(symbols)
    args = [symbols[n] for n in names]
    lam = {
        key: sp.lambdify(args, mat, "numpy")
        for key, mat in (("M", m_sym), ("K", k_sym), ("C", c_sym), ("total", total_mass))
    }
    out = np.array([[float(v) for v in row] for row in out_rows]).reshape(len(out_rows), len(allc))
    return names, lam, out, (len(q), len(z), len(u))


def reference(model: Model, params, active=None) -> Reference:
    """The reference matrices of ``model`` for one parameter vector (or set name).

    ``active``: names of the elements that act (default all), as ``Model.matrices(active=)``.
    """
    if isinstance(params, str):
        values = model.parameter_set(params).values
    else:
        values = dict(zip(model.parameter_names, np.asarray(params, dtype=float), strict=True))
    names, lam, out, (n, na, nb) = _symbolic(model, None if active is None else frozenset(active))
    args = [float(values[x]) for x in names]
    mats = {key: np.array(f(*args), dtype=float) for key, f in lam.items()}
    return Reference(mats["M"], mats["C"], mats["K"], n, na, nb, out, float(mats["total"]))


def project_to_extended(mats, n_base: int = 1):
    """The package's partitioned :class:`Matrices` written over ``[q, z, u]`` like the reference.

    Only the rows that eq 31 uses are filled: those of ``q`` and ``z`` (the package keeps no
    rows of the base coordinates); compare ``[: n + na]`` rows.
    """
    n = mats.M_FF.shape[0]
    na = mats.n_arms
    nt = n + na + n_base
    km, cm = mats.arm_stiffness, mats.arm_damping
    d = np.hstack([mats.arm_d_free, mats.arm_d_base])  # (na, n + nb)
    qu = np.r_[np.arange(n), np.arange(n + na, nt)]
    zi = np.arange(n, n + na)
    M = np.zeros((nt, nt))
    C = np.zeros((nt, nt))
    K = np.zeros((nt, nt))
    M[:n, :n] = mats.M_FF
    M[:n, n + na :] = mats.M_FC
    C[:n, :n] = mats.C_FF
    C[:n, n + na :] = mats.C_FC
    K[:n, :n] = mats.K_FF
    K[:n, n + na :] = mats.K_FC
    # arms: 1/2 k_m (d r - z)^2 -> k_m d d^T on (q, [q u]), -k_m d on (q, z) and (z, [q u]),
    # k_m on (z, z); the dashpot c on (z, z)
    arm_qu = d.T @ (km[:, None] * d)
    K[np.ix_(np.arange(n), qu)] += arm_qu[:n]
    K[np.ix_(np.arange(n), zi)] -= (d[:, :n] * km[:, None]).T
    K[np.ix_(zi, qu)] -= d * km[:, None]
    K[zi, zi] += km
    C[zi, zi] += cm
    return M, C, K


def state_space(ref: Reference):
    """First-order form of the reference: ``x = [q, qdot, z]``, ``x' = A x + B0 u + B1 u'``.

    Built from the extended matrices alone: ``M_qq qddot + C_qq qdot + C_qu udot + K_qq q +
    K_qz z + K_qu u = 0`` and the massless strokes ``C_zz zdot + K_zq q + K_zz z + K_zu u = 0``.
    """
    n, na, nb = ref.n, ref.na, ref.nb
    q = np.arange(n)
    z = np.arange(n, n + na)
    u = np.arange(n + na, n + na + nb)
    ix = np.ix_
    assert np.all(ref.M[ix(q, u)] == 0), "bodies riding on the base are not supported here"
    minv = np.linalg.inv(ref.M[ix(q, q)])
    ns = 2 * n + na
    A = np.zeros((ns, ns))
    B0 = np.zeros((ns, nb))
    B1 = np.zeros((ns, nb))
    A[:n, n : 2 * n] = np.eye(n)
    A[n : 2 * n, :n] = -minv @ ref.K[ix(q, q)]
    A[n : 2 * n, n : 2 * n] = -minv @ ref.C[ix(q, q)]
    A[n : 2 * n, 2 * n :] = -minv @ ref.K[ix(q, z)]
    B0[n : 2 * n] = -minv @ ref.K[ix(q, u)]
    B1[n : 2 * n] = -minv @ ref.C[ix(q, u)]
    if na:
        czinv = np.linalg.inv(ref.C[ix(z, z)])
        A[2 * n :, :n] = -czinv @ ref.K[ix(z, q)]
        A[2 * n :, 2 * n :] = -czinv @ ref.K[ix(z, z)]
        B0[2 * n :] = -czinv @ ref.K[ix(z, u)]
    return A, B0, B1


def frequency_response(ref: Reference, f_hz):
    """Transmissibility at the outputs ``(n_freq, n_out)`` and normalized apparent mass.

    Own solve of the extended system ``(K - w^2 M + i w C) [q; z] = -(...) u`` (one base), and
    the apparent mass from the base's generalized force (eq 33's sum of the sole-element forces,
    with the arms included), over the plate acceleration and the total body mass.
    """
    assert ref.nb == 1
    w = 2 * np.pi * np.asarray(f_hz, dtype=float)
    nf = ref.n + ref.na
    Z = ref.K[None] - (w**2)[:, None, None] * ref.M[None] + 1j * w[:, None, None] * ref.C[None]
    x = -np.linalg.solve(Z[:, :nf, :nf], Z[:, :nf, nf:])[..., 0]  # (n_freq, n + na)
    full = np.concatenate([x, np.ones((w.size, 1))], axis=1)  # u = 1
    t = full @ ref.out.T
    force = np.einsum("fj,fj->f", Z[:, nf, :], full)  # dU/du + dD/du_dot, per unit u
    am = force / (-(w**2)) / ref.total_mass
    return t, am


def make_model(name: str) -> Model:
    """A *fresh* fas7, layered fas7 or walk7 from the model files (never a cached object).

    ``biodyn.models.fas7()`` returns one cached object whose kinematics are computed once; the
    reference tests build their own so that the package's assembly runs inside each test.
    """
    from biodyn.model import load_model
    from biodyn.model.layers import add_layer
    from biodyn.models import builtin_path

    if name == "walk7":
        return load_model(builtin_path("walk7"))
    if name == "fas7-sls":  # element d as a standard linear solid (paper section 2 reading)
        import tomllib

        from biodyn.model.loader import model_from_dict

        data = tomllib.loads(builtin_path("fas7").read_text(encoding="utf-8"))
        for e in data["elements"]:
            if e["name"] == "d":
                e["type"], e["ratio"] = "standard_linear_solid", "r_d"
        return model_from_dict(data)  # still named fas7: the same model, another reading of d
    fas7 = load_model(builtin_path("fas7"))
    if name == "fas7":
        return fas7
    if name == "fas7+mat":
        return add_layer(fas7, stiffness=5.0e4, damping=200.0, mass=0.5, name="mat")
    if name == "fas7+heel":
        return add_layer(fas7, stiffness=1.0e5, damping=50.0, mass=0.1, name="heel", under=["e"])
    raise KeyError(name)


def low_frequency_terms(ref: Reference):
    """Second-order low-frequency expansion ``T = 1 + w^2 t2``, ``am = 1 + w^2 a2`` (one base).

    At ``w -> 0`` the Maxwell arms relax (no dashpot force), so the static stiffness is the
    stiffness with the arm strokes condensed out, ``K_s = K_qq - K_qz K_zz^-1 K_zq`` (and the same
    for the base column). The static motion per unit plate displacement is ``s = -K_s^-1 K_su``
    (a rigid translation for a model standing on the plate), and the first inertial correction
    is ``r = s + w^2 K_s^-1 M s``: ``t2 = out K_s^-1 M s``, ``a2 = s^T M K_s^-1 M s / m_total``.
    Damping first appears at order ``w^3``.
    """
    n, na = ref.n, ref.na
    q, z, u = slice(0, n), slice(n, n + na), slice(n + na, None)

    def condense(cols):
        if not na:
            return ref.K[q, cols]
        return ref.K[q, cols] - ref.K[q, z] @ np.linalg.solve(ref.K[z, z], ref.K[z, cols])

    k_s = condense(q)
    s = -np.linalg.solve(k_s, condense(u))[:, 0]
    m = ref.M[q, q]
    corr = np.linalg.solve(k_s, m @ s)
    return (
        ref.out[:, q] @ s + ref.out[:, u][:, 0],
        ref.out[:, q] @ corr,
        float(s @ m @ corr) / ref.total_mass,
    )


def low_frequency_series(ref: Reference, order: int):
    """Taylor coefficients in ``s = i w`` of the reference's T and apparent mass (one base).

    ``Z(s) = K + s C + s^2 M`` over the extended coordinates; the response per unit plate
    displacement ``X(s) = sum_j s^j X_j`` of the free coordinates and arm strokes solves
    ``Z_ff X = -Z_fu``, term by term: ``K_ff X_j = -(K_fu [j=0] + C_fu [j=1] + M_fu [j=2])
    - C_ff X_{j-1} - M_ff X_{j-2}``. The plate force is ``Z_u [X; 1]`` (eq 33), whose ``s^0`` and
    ``s^1`` terms vanish (static equilibrium, no damping in a rigid translation), so the
    apparent mass ``F / (s^2 m)`` has coefficients ``f_{j+2} / m``. Returns ``t`` of shape
    ``(order + 1, n_out)`` (``t[0] = 1`` for a model standing on the plate) and ``a`` of shape
    ``(order + 1,)``.
    """
    assert ref.nb == 1
    nf = ref.n + ref.na
    f, u = slice(0, nf), slice(nf, None)
    kff = ref.K[f, f]
    mats = (ref.K, ref.C, ref.M)  # coefficients of s^0, s^1, s^2
    xs = []  # X_j over [q, z, u] (u = 1 at order 0, 0 after)
    for j in range(order + 3):
        rhs = np.zeros(nf)
        for d, mat in enumerate(mats):
            if j - d >= 0:
                rhs -= mat[f, f] @ xs[j - d][f] if j - d < len(xs) else 0.0
                if j == d:
                    rhs -= mat[f, u][:, 0]
        x = np.zeros(nf + 1)
        x[f] = np.linalg.solve(kff, rhs)
        x[nf] = 1.0 if j == 0 else 0.0
        xs.append(x)
    t = np.array([ref.out @ x for x in xs[: order + 1]])
    force = [sum(mats[d][nf] @ xs[j - d] for d in range(3) if j - d >= 0) for j in range(order + 3)]
    a = np.array(force[2 : order + 3]) / ref.total_mass
    return t, a, np.array(force[:2])


def static_position(model: Model, ref: str) -> tuple[float, float]:
    """Static (x, y) of a point reference, from the exact geometry at rest."""
    coord = {b.coordinate: 0 for b in model.bodies}
    p = _position(model, ref, coord)
    return float(p[0]), float(p[1])
