"""A model as data, and the linearized equations of motion assembled from it.

Linearization (Appendix B of Chadefaux et al. 2020, eqs 20-31): for small motions about the
static posture, the position of every point is linear in the generalized coordinates,
``delta p = J_p r`` with ``r = [r_dof; r_in]`` (eq 20). The kinetic energy (eq 23) then gives
``M = sum_j m_j (Jx_j^T Jx_j + Jy_j^T Jy_j) + I_j e_j e_j^T`` (centres of mass ``j``), and every
element whose deformation is ``Delta = d r`` contributes ``k d^T d`` to ``K`` (eq 24) and
``c d^T d`` to ``C`` (eq 25). Partitioning ``r`` into free and imposed coordinates gives the
``FF`` and ``FC`` blocks of eqs 28-30 and the right-hand side of eq 31.

What is neglected, as in the paper: the geometric stiffness of the static preload (gravity
acting through the rotations), and changes of element direction with motion (second order).

Matrices are computed for a batch of parameter sets at once: the element geometry ``d^T d`` is
precomputed, and ``K = einsum('se,eij->sij', k, G)``.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from numbers import Real
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biodyn.errors import ModelFileError, ParameterError
from biodyn.model.components import (
    Base,
    Body,
    Element,
    KelvinVoigt,
    Output,
    PointMass,
    Segment,
    Slider,
    StandardLinearSolid,
)
from biodyn.model.parameters import (
    Parameters,
    ParameterSet,
    ParameterSpec,
    as_parameter_array,
    read_parameters,
)

__all__ = ["STANDARD_GRAVITY", "Matrices", "Model", "PointKinematics"]

STANDARD_GRAVITY = 9.80665  # m/s^2, ISO 80000-3

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PointKinematics:
    """Static position and linearized motion of a point.

    ``jacobian`` has shape ``(2, n_coordinates)`` (x and y rows) over all coordinates, free ones
    first, then the imposed (base) ones.
    """

    position: FloatArray
    jacobian: FloatArray


@dataclass(frozen=True)
class Matrices:
    """Linearized equations of motion, eq 31, for one parameter set or a batch.

    Arrays have a leading batch axis when the parameters had one: ``M_FF`` is ``(n, n)`` or
    ``(n_sets, n, n)``; the ``FC`` blocks have ``n_base`` columns. ``C_FF`` and ``K_FF`` hold the
    Kelvin-Voigt elements and the relaxed spring of every standard linear solid; the Maxwell arms
    of the standard linear solids are kept apart in ``arm_*`` (they are frequency dependent):
    ``arm_stiffness`` and ``arm_damping`` are ``(..., n_arms)``, ``arm_d_free`` is
    ``(n_arms, n)`` and ``arm_d_base`` is ``(n_arms, n_base)`` (deformation rows).
    """

    M_FF: FloatArray
    C_FF: FloatArray
    K_FF: FloatArray
    M_FC: FloatArray
    C_FC: FloatArray
    K_FC: FloatArray
    arm_stiffness: FloatArray
    arm_damping: FloatArray
    arm_d_free: FloatArray
    arm_d_base: FloatArray

    @property
    def n_arms(self) -> int:
        """Number of Maxwell arms (internal states)."""
        return int(self.arm_d_free.shape[0])

    def dynamic_stiffness(self, omega: ArrayLike) -> tuple[NDArray[np.complex128], ...]:
        """Complex dynamic stiffness ``Z_FF(w)`` and ``Z_FC(w)`` for angular frequencies ``w``.

        Returns arrays of shape ``(..., n_freq, n, n)`` and ``(..., n_freq, n, n_base)``, the batch
        axis (if any) first. ``Z = K - w^2 M + i w C + sum_arms k_m i w c / (k_m + i w c) d^T d``.
        """
        w = np.asarray(omega, dtype=float)
        w1 = w[:, None, None]
        w2 = (w**2)[:, None, None]
        arm_re = arm_im = None
        if self.n_arms:
            km = self.arm_stiffness[..., None, :]
            wc = w[:, None] * self.arm_damping[..., None, :]
            # k_m i w c / (k_m + i w c), split into real and imaginary parts
            den = km**2 + wc**2
            arm_re, arm_im = km * wc**2 / den, km**2 * wc / den  # (..., n_freq, n_arms)

        def assemble(k: FloatArray, c: FloatArray, m: FloatArray, d_other: FloatArray) -> Any:
            z = np.empty((*k.shape[:-2], w.size, *k.shape[-2:]), dtype=complex)
            z.real = k[..., None, :, :] - w2 * m[..., None, :, :]
            z.imag = w1 * c[..., None, :, :]
            if arm_re is not None:
                # sum over arms of arm(w) d d^T as real matrix products (BLAS), not einsum
                geom = np.einsum("ai,aj->aij", self.arm_d_free, d_other).reshape(self.n_arms, -1)
                shape = z.shape
                z.real += (arm_re @ geom).reshape(shape)
                z.imag += (arm_im @ geom).reshape(shape)
            return z

        z_ff = assemble(self.K_FF, self.C_FF, self.M_FF, self.arm_d_free)
        z_fc = assemble(self.K_FC, self.C_FC, self.M_FC, self.arm_d_base)
        return z_ff, z_fc


@dataclass(frozen=True)
class Model:
    """A lumped-parameter model: bodies, elements, outputs and named parameter sets.

    Build one with :func:`biodyn.model.load_model` from a TOML file, with the built-in factories
    in :mod:`biodyn.models`, or directly from the component objects. The analyses in
    :mod:`biodyn.vibration.frequency`, :mod:`biodyn.vibration.modal` and :mod:`biodyn.walking.simulation` are functions of a model
    and a parameter vector.
    """

    name: str
    bodies: tuple[Body, ...]
    elements: tuple[Element, ...]
    parameter_specs: tuple[ParameterSpec, ...]
    parameter_sets: tuple[ParameterSet, ...] = ()
    outputs: tuple[Output, ...] = ()
    description: str = ""
    default_set: str | None = None
    metadata: Mapping[str, object] = field(default_factory=dict)
    #: named support configurations: name -> elements that do NOT act in it (e.g. a foot in swing)
    configurations: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._validate()

    def __repr__(self) -> str:
        sets = ", ".join(self.parameter_set_names) or "none"
        return (
            f"<Model {self.name}: {self.n_dof} DOF, {len(self.elements)} elements, "
            f"{len(self.parameter_specs)} parameters, "
            f"outputs {', '.join(self.output_names) or 'none'}, "
            f"sets {sets}>"
        )

    # ------------------------------------------------------------------ structure
    @cached_property
    def coordinate_names(self) -> tuple[str, ...]:
        """Free coordinates (``r_dof``, eq 21), in the order of the bodies."""
        return tuple(b.coordinate for b in self.bodies if not isinstance(b, Base))

    @cached_property
    def base_names(self) -> tuple[str, ...]:
        """Imposed coordinates (``r_in``, eq 22)."""
        return tuple(b.coordinate for b in self.bodies if isinstance(b, Base))

    @property
    def n_dof(self) -> int:
        """Number of free coordinates."""
        return len(self.coordinate_names)

    @cached_property
    def parameter_names(self) -> tuple[str, ...]:
        """Parameter names, in the order of parameter vectors."""
        return tuple(p.name for p in self.parameter_specs)

    @property
    def element_names(self) -> tuple[str, ...]:
        """Element names, in order."""
        return tuple(e.name for e in self.elements)

    @property
    def output_names(self) -> tuple[str, ...]:
        """Measurement point names, in order."""
        return tuple(o.name for o in self.outputs)

    @property
    def parameter_set_names(self) -> tuple[str, ...]:
        """Names of the parameter sets shipped with the model."""
        return tuple(s.name for s in self.parameter_sets)

    def body(self, name: str) -> Body:
        """The body called ``name``."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise ModelFileError(f"model {self.name} has no body {name!r}")

    def active_elements(self, configuration: str | None = None) -> tuple[str, ...]:
        """Names of the elements acting in a named support configuration (None: all)."""
        if configuration is None:
            return self.element_names
        if configuration not in self.configurations:
            known = ", ".join(self.configurations) or "none"
            raise ModelFileError(
                f"model {self.name} has no support configuration {configuration!r}; known: {known}"
            )
        off = set(self.configurations[configuration])
        return tuple(n for n in self.element_names if n not in off)

    def parameter_set(self, name: str) -> ParameterSet:
        """The parameter set called ``name``."""
        for s in self.parameter_sets:
            if s.name == name:
                return s
        known = ", ".join(self.parameter_set_names) or "none"
        raise ParameterError(f"model {self.name} has no parameter set {name!r}; known: {known}")

    def parameters(self, name: str | os.PathLike[str] | None = None) -> Parameters:
        """A named parameter set, or a parameter file, as :class:`Parameters` (default set: None).

        The result is a vector in ``parameter_names`` order that also knows names, units,
        bounds and sources: ``p["k_e"]``, ``p.replace(k_e=2e4)``, ``dict(p)``. Each call gives
        a fresh object, writable by position like the plain vectors of earlier versions
        (``p[3] = x`` changes that object only, and not its sources); by name it is immutable:
        ``p["k_e"] = x`` raises a ParameterError pointing to ``p.replace(k_e=x)``, which keeps
        the sources right. A path (a ``.toml`` name or an existing file) reads a complete
        parameter file.
        """
        if name is None:
            if self.default_set is None:
                raise ParameterError(f"model {self.name} has no default parameter set; name one")
            name = self.default_set
        if not isinstance(name, (str, os.PathLike)):
            raise ParameterError(
                f"a parameter set is named by a string or a parameter-file path; "
                f"got {type(name).__name__}: give one of {', '.join(self.parameter_set_names)}"
            )
        if isinstance(name, os.PathLike) or (
            name not in self.parameter_set_names
            and (name.endswith(".toml") or os.path.isfile(name))
        ):
            return read_parameters(name, self)
        s = self.parameter_set(name)
        return Parameters.from_values(
            self.parameter_specs,
            s.values,
            sources=s.sources,
            default_source=s.source,
            set_name=s.name,
            model_name=self.name,
        )

    def parameter_vector(
        self, values: Mapping[str, float], base: ArrayLike | None = None
    ) -> FloatArray:
        """Turn a mapping name -> value into a vector; names missing from it come from ``base``."""
        if not isinstance(values, Mapping):
            raise ParameterError(f"values must be a mapping name -> number; got {values!r}")
        bad = [k for k, v in values.items() if isinstance(v, bool) or not isinstance(v, Real)]
        if bad:
            raise ParameterError(
                f"parameter {bad[0]}: expected a real number, got {values[bad[0]]!r}"
            )
        unknown = sorted(set(values) - set(self.parameter_names))
        if unknown:
            raise ParameterError(
                f"unknown parameter {unknown[0]!r} for model {self.name}; "
                f"known: {', '.join(self.parameter_names)}"
            )
        out = np.zeros(len(self.parameter_names))
        if base is not None:
            out[:] = as_parameter_array(base, self.parameter_names, allow_batch=False)
        else:
            missing = [n for n in self.parameter_names if n not in values]
            if missing:
                raise ParameterError(f"no value for parameter {missing[0]!r} of model {self.name}")
        for i, n in enumerate(self.parameter_names):
            if n in values:
                out[i] = float(values[n])
        return as_parameter_array(out, self.parameter_names, allow_batch=False)

    # ------------------------------------------------------------------ kinematics
    @cached_property
    def _coordinate_index(self) -> dict[str, int]:
        names = self.coordinate_names + self.base_names
        return {n: i for i, n in enumerate(names)}

    @cached_property
    def _kinematics_cache(self) -> dict[str, PointKinematics]:
        return {}

    def point(self, ref: str) -> PointKinematics:
        """Static position and Jacobian of a point reference (``"m_b"``, ``"toes@distal"``)."""
        cache = self._kinematics_cache
        if ref in cache:
            return cache[ref]
        result = self._resolve_point(ref, depth=0)
        cache[ref] = result
        return result

    def _resolve_point(self, ref: str, depth: int) -> PointKinematics:
        if depth > len(self.bodies):
            raise ModelFileError(f"model {self.name}: segments are hinged in a loop at {ref!r}")
        n_all = len(self.coordinate_names) + len(self.base_names)
        name, _, frac_text = ref.partition("@")
        body = self.body(name)
        if not isinstance(body, Segment):
            if frac_text:
                raise ModelFileError(
                    f"model {self.name}: point {ref!r} has a fraction but {name} is not a segment"
                )
            jac = np.zeros((2, n_all))
            jac[1, self._coordinate_index[body.coordinate]] = 1.0
            return PointKinematics(np.asarray(body.position, dtype=float), jac)
        frac = _parse_fraction(frac_text, ref, self.name) if frac_text else 0.0
        root = self._resolve_point(body.proximal, depth + 1)
        phi = np.deg2rad(body.angle_deg)
        axis = np.array([np.cos(phi), np.sin(phi)])
        normal = np.array([-np.sin(phi), np.cos(phi)])
        arm = frac * body.length
        jac = root.jacobian.copy()
        jac[:, self._coordinate_index[body.coordinate]] += arm * normal
        return PointKinematics(root.position + arm * axis, jac)

    @cached_property
    def _element_rows(self) -> FloatArray:
        """Deformation rows ``d`` (n_elements, n_all): ``Delta = d @ r``."""
        rows = []
        for e in self.elements:
            p0, p1 = (self.point(r) for r in e.between)
            if e.direction == "vertical":
                n = np.array([0.0, 1.0])
            else:
                span = p1.position - p0.position
                length = float(np.hypot(*span))
                if length == 0.0:
                    raise ModelFileError(
                        f"model {self.name}: element {e.name} is axial but its two points coincide; "
                        "use direction = 'vertical' or move a point"
                    )
                n = span / length
            rows.append(n @ (p1.jacobian - p0.jacobian))
        return np.array(rows).reshape(len(self.elements), -1)

    def element_deformation_matrix(self) -> FloatArray:
        """Matrix ``D`` (n_elements, n_dof + n_base) with element deformations ``Delta = D r``."""
        return self._element_rows.copy()

    @cached_property
    def _param_index(self) -> dict[str, int]:
        return {n: i for i, n in enumerate(self.parameter_names)}

    @cached_property
    def _element_param_columns(self) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp]]:
        """Indices of the stiffness, damping and ratio (-1 if none) parameter of each element."""
        pi = self._param_index
        k = np.array([pi[e.stiffness] for e in self.elements], dtype=np.intp)
        c = np.array([pi[e.damping] for e in self.elements], dtype=np.intp)
        r = np.array(
            [pi[e.ratio] if isinstance(e, StandardLinearSolid) else -1 for e in self.elements],
            dtype=np.intp,
        )
        return k, c, r

    def element_stiffness(self, params: ArrayLike) -> FloatArray:
        """Stiffness of every element (relaxed stiffness for standard linear solids), ``(..., n_el)``."""
        p = as_parameter_array(params, self.parameter_names)
        return p[..., self._element_param_columns[0]]

    def element_damping(self, params: ArrayLike) -> FloatArray:
        """Dashpot coefficient of every element, ``(..., n_el)``."""
        p = as_parameter_array(params, self.parameter_names)
        return p[..., self._element_param_columns[1]]

    # ------------------------------------------------------------------ assembly
    @cached_property
    def mass_matrix_full(self) -> FloatArray:
        """Mass matrix over all coordinates (free then base), eq 28, from eq 23."""
        n_all = len(self.coordinate_names) + len(self.base_names)
        m = np.zeros((n_all, n_all))
        for b in self.bodies:
            if isinstance(b, PointMass):
                i = self._coordinate_index[b.coordinate]
                m[i, i] += b.mass
            elif isinstance(b, Segment):
                cm = self.point(f"{b.name}@{b.com_fraction!r}")
                m += b.mass * (cm.jacobian.T @ cm.jacobian)
                i = self._coordinate_index[b.coordinate]
                m[i, i] += b.moment_of_inertia
        return m

    @cached_property
    def _mass_parameter_columns(self) -> tuple[NDArray[np.intp], NDArray[np.intp], FloatArray]:
        """Coordinate index, parameter column and default value of each parameter-named mass."""
        bs = [b for b in self.bodies if isinstance(b, PointMass) and b.mass_parameter]
        coord = np.array([self._coordinate_index[b.coordinate] for b in bs], dtype=np.intp)
        col = np.array([self._param_index[str(b.mass_parameter)] for b in bs], dtype=np.intp)
        return coord, col, np.array([b.mass for b in bs], dtype=float)

    def mass_matrix(self, params: ArrayLike | str | None = None) -> FloatArray:
        """Mass matrix over all coordinates for a parameter vector or batch, ``(..., N, N)``.

        Equal to :attr:`mass_matrix_full` unless point masses are named by parameters
        (``mass = "m_b"`` in the model file), whose values then come from ``params``.
        """
        coord, col, nominal = self._mass_parameter_columns
        if params is None and not coord.size:
            return self.mass_matrix_full
        p = self._as_params(params)
        m = np.broadcast_to(self.mass_matrix_full, (*p.shape[:-1], *self.mass_matrix_full.shape))
        if not coord.size:
            return m
        m = m.copy()
        m[..., coord, coord] += p[..., col] - nominal
        return m

    def static_mass(self, params: ArrayLike | str | None = None) -> FloatArray | float:
        """Mass of a rigid vertical translation of the whole model (kg), per parameter set."""
        s = self.rigid_translation()
        m = self.mass_matrix(params)
        out = np.einsum("i,...ij,j->...", s, m, s)
        return float(out) if np.ndim(out) == 0 else out

    @property
    def total_mass(self) -> float:
        """Sum of all body masses (kg)."""
        return float(sum(b.mass for b in self.bodies if isinstance(b, PointMass | Segment)))

    def gravity_forces(
        self, g: float = STANDARD_GRAVITY, params: ArrayLike | str | None = None
    ) -> FloatArray:
        """Generalized gravity forces on the free coordinates (N or N m), gravity along -y.

        ``params`` (one vector or set name) gives the point masses named by parameters
        (``mass = "m_b"``), as in :meth:`mass_matrix`; default: the default set's values.
        """
        f = np.zeros(len(self.coordinate_names) + len(self.base_names))
        p = None if params is None else self._as_params(params)
        if p is not None and p.ndim != 1:
            raise ParameterError("gravity_forces takes one parameter set, shape (n_params,)")
        for b in self.bodies:
            if isinstance(b, PointMass):
                mass = b.mass
                if p is not None and b.mass_parameter:
                    mass = float(p[self._param_index[b.mass_parameter]])
                f[self._coordinate_index[b.coordinate]] -= mass * g
            elif isinstance(b, Segment):
                cm = self.point(f"{b.name}@{b.com_fraction!r}")
                f -= b.mass * g * cm.jacobian[1]
        return f[: self.n_dof]

    def matrices(
        self, params: ArrayLike | str | None = None, *, active: Iterable[str] | None = None
    ) -> Matrices:
        """Assemble ``M``, ``C``, ``K`` (eqs 28-30) partitioned as in eq 31.

        Parameters
        ----------
        params : array_like, str or None
            Parameter vector ``(n_params,)``, batch ``(n_sets, n_params)``, or the name of a
            parameter set (``None``: the default set).
        active : iterable of str, optional
            Names of the elements that act (all by default); the others are left out, as the
            ground springs of a foot in swing.

        Returns
        -------
        Matrices
        """
        p = self._as_params(params)
        mask = self._active_mask(active)
        k_col, c_col, r_col = self._element_param_columns
        k = p[..., k_col] * mask
        c = p[..., c_col] * mask
        is_sls = r_col >= 0
        kv_c = np.where(is_sls, 0.0, c)
        n = self.n_dof
        d = self._element_rows
        sets = int(np.prod(p.shape[:-1], dtype=np.int64))
        _check_matrices_budget(d.shape[0], d.shape[1], sets, self.name)
        geom = np.einsum("ei,ej->eij", d, d)
        k_full = np.einsum("...e,eij->...ij", k, geom)
        c_full = np.einsum("...e,eij->...ij", kv_c, geom)
        m_full = np.broadcast_to(self.mass_matrix(p), k_full.shape)
        sls = np.nonzero(is_sls & mask.astype(bool))[0]
        arm_k = p[..., r_col[sls]] * p[..., k_col[sls]]
        arm_c = p[..., c_col[sls]]
        return Matrices(
            M_FF=np.ascontiguousarray(m_full[..., :n, :n]),
            C_FF=c_full[..., :n, :n],
            K_FF=k_full[..., :n, :n],
            M_FC=np.ascontiguousarray(m_full[..., :n, n:]),
            C_FC=c_full[..., :n, n:],
            K_FC=k_full[..., :n, n:],
            arm_stiffness=arm_k,
            arm_damping=arm_c,
            arm_d_free=d[sls, :n],
            arm_d_base=d[sls, n:],
        )

    def output_matrix(self, names: Sequence[str] | None = None) -> tuple[FloatArray, FloatArray]:
        """Rows giving the displacement of outputs (vertical, or x for horizontal ones) from free
        and base coordinates."""
        outs = self.outputs if names is None else tuple(self.output(n) for n in names)
        if not outs:
            raise ModelFileError(
                f"model {self.name} has no measurement points ([[outputs]] in its model file); "
                "transmissibility, power and synthetic curves need a base-excited model with "
                "outputs, such as fas7"
            )
        rows = [self.point(o.point).jacobian[0 if o.direction == "horizontal" else 1] for o in outs]
        jac = np.array(rows).reshape(len(outs), -1)
        return jac[:, : self.n_dof], jac[:, self.n_dof :]

    @property
    def horizontal_output_names(self) -> tuple[str, ...]:
        """``NAME_x`` for every declared vertical output: their horizontal (x) twins."""
        return tuple(f"{o.name}_x" for o in self.outputs if o.direction == "vertical")

    def output(self, name: str) -> Output:
        """The output called ``name``.

        Besides the declared outputs, ``NAME_x`` is the horizontal (x) motion of the point of a
        declared vertical output ``NAME`` (the paper's x response of that point), unless the
        model file declares an output of that name itself.
        """
        for o in self.outputs:
            if o.name == name:
                return o
        if name.endswith("_x"):
            for o in self.outputs:
                if o.name == name[:-2] and o.direction == "vertical":
                    return Output(
                        name=name,
                        point=o.point,
                        description=f"horizontal (x) motion of {o.name}",
                        direction="horizontal",
                    )
        raise ModelFileError(
            f"model {self.name} has no output {name!r}; known: {', '.join(self.output_names)} "
            f"(and their horizontal twins NAME_x)"
        )

    def rigid_translation(self) -> FloatArray:
        """Coordinates (free then base) of a unit rigid vertical translation of everything."""
        r = np.zeros(len(self.coordinate_names) + len(self.base_names))
        for b in self.bodies:
            if not isinstance(b, Segment):
                r[self._coordinate_index[b.coordinate]] = 1.0
        return r

    def with_parameter_sets(self, *sets: ParameterSet) -> Model:
        """A copy with extra (or replaced) parameter sets."""
        keep = [s for s in self.parameter_sets if s.name not in {x.name for x in sets}]
        return Model(
            name=self.name,
            bodies=self.bodies,
            elements=self.elements,
            parameter_specs=self.parameter_specs,
            parameter_sets=(*keep, *sets),
            outputs=self.outputs,
            description=self.description,
            default_set=self.default_set,
            metadata=self.metadata,
            configurations=self.configurations,
        )

    # ------------------------------------------------------------------ helpers
    def _as_params(self, params: ArrayLike | str | None) -> FloatArray:
        if params is None or isinstance(params, str | os.PathLike):
            return np.asarray(self.parameters(params))
        return as_parameter_array(params, self.parameter_names)

    def _active_mask(self, active: Iterable[str] | None) -> FloatArray:
        if active is None:
            return np.ones(len(self.elements))
        names = set(active)
        unknown = sorted(names - set(self.element_names))
        if unknown:
            raise ModelFileError(
                f"model {self.name} has no element {unknown[0]!r}; "
                f"known: {', '.join(self.element_names)}"
            )
        return np.array([1.0 if e.name in names else 0.0 for e in self.elements])

    def _validate(self) -> None:
        names = [b.name for b in self.bodies]
        dup = _first_duplicate(names)
        if dup:
            raise ModelFileError(f"model {self.name}: two bodies are called {dup!r}")
        coords = [b.coordinate for b in self.bodies]
        dup = _first_duplicate(coords)
        if dup:
            raise ModelFileError(f"model {self.name}: two bodies share coordinate {dup!r}")
        for b in self.bodies:
            if isinstance(b, PointMass | Segment):
                _check_positive(self.name, f"mass of {b.name}", b.mass)
            if isinstance(b, Segment):
                _check_positive(self.name, f"length of {b.name}", b.length)
                if b.inertia is not None:
                    _check_positive(self.name, f"inertia of {b.name}", b.inertia)
                if not np.isfinite(b.angle_deg):
                    raise ModelFileError(f"model {self.name}: angle of {b.name} is not finite")
                if not 0.0 <= b.com_fraction <= 1.0:
                    raise ModelFileError(
                        f"model {self.name}: com_fraction of {b.name} must be in [0, 1]"
                    )
            for v in getattr(b, "position", (0.0, 0.0)):
                if not np.isfinite(v):
                    raise ModelFileError(f"model {self.name}: position of {b.name} is not finite")
        if not any(isinstance(b, Base) for b in self.bodies):
            raise ModelFileError(f"model {self.name}: no base (support); add a body of type 'base'")
        pnames = [p.name for p in self.parameter_specs]
        dup = _first_duplicate(pnames)
        if dup:
            raise ModelFileError(f"model {self.name}: parameter {dup!r} is declared twice")
        for spec in self.parameter_specs:
            if not (0 < spec.lower < spec.upper and np.isfinite(spec.upper)):
                raise ModelFileError(
                    f"model {self.name}: bounds of {spec.name} must satisfy 0 < lower < upper; "
                    f"got [{spec.lower:g}, {spec.upper:g}]"
                )
        for b in self.bodies:
            if isinstance(b, PointMass) and b.mass_parameter and b.mass_parameter not in pnames:
                raise ModelFileError(
                    f"model {self.name}: mass of {b.name} names undeclared parameter "
                    f"{b.mass_parameter!r}"
                )
        dup = _first_duplicate([e.name for e in self.elements])
        if dup:
            raise ModelFileError(f"model {self.name}: two elements are called {dup!r}")
        for e in self.elements:
            refs = [e.stiffness, e.damping]
            if isinstance(e, StandardLinearSolid):
                refs.append(e.ratio)
            for r in refs:
                if r not in pnames:
                    raise ModelFileError(
                        f"model {self.name}: element {e.name} uses undeclared parameter {r!r}"
                    )
            if e.direction not in ("vertical", "axial"):
                raise ModelFileError(
                    f"model {self.name}: element {e.name} direction must be 'vertical' or 'axial'"
                )
            for ref in e.between:
                self.point(ref)
        for o in self.outputs:
            self.point(o.point)
        for s in self.parameter_sets:
            unknown = sorted(set(s.values) - set(pnames))
            if unknown:
                raise ModelFileError(
                    f"model {self.name}: parameter set {s.name} sets unknown parameter {unknown[0]!r}"
                )
            missing = [n for n in pnames if n not in s.values]
            if missing:
                raise ModelFileError(
                    f"model {self.name}: parameter set {s.name} has no value for {missing[0]!r}"
                )
            for n, v in s.values.items():
                if not (np.isfinite(v) and v > 0):
                    raise ModelFileError(
                        f"model {self.name}: parameter set {s.name}: {n} must be positive; got {v!r}"
                    )
        for cname, off in self.configurations.items():
            unknown = sorted(set(off) - set(self.element_names))
            if unknown:
                raise ModelFileError(
                    f"model {self.name}: configuration {cname} names unknown element {unknown[0]!r}"
                )
        if self.default_set is not None and self.default_set not in self.parameter_set_names:
            raise ModelFileError(
                f"model {self.name}: default parameter set {self.default_set!r} is not defined"
            )


def _parse_fraction(text: str, ref: str, model: str) -> float:
    aliases = {"proximal": 0.0, "distal": 1.0, "middle": 0.5}
    if text in aliases:
        return aliases[text]
    try:
        value = float(text)
    except ValueError:
        raise ModelFileError(
            f"model {model}: point {ref!r}: after '@' give a fraction in [0, 1] or "
            "proximal/middle/distal"
        ) from None
    if not 0.0 <= value <= 1.0:
        raise ModelFileError(f"model {model}: point {ref!r}: fraction must be in [0, 1]")
    return value


def _first_duplicate(items: Iterable[str]) -> str | None:
    seen: set[str] = set()
    for x in items:
        if x in seen:
            return x
        seen.add(x)
    return None


def _check_positive(model: str, what: str, value: float) -> None:
    if not (np.isfinite(value) and value > 0):
        raise ModelFileError(f"model {model}: {what} must be a positive number; got {value!r}")


# re-exported for type checkers of callers
_ = (KelvinVoigt, Slider)


def _check_matrices_budget(n_elements: int, n: int, sets: int, name: str) -> None:
    """Memory of :meth:`Model.matrices`: the geometry tensor (elements x N^2) and the three
    ``(sets, N, N)`` matrices, 8 x N^2 x (elements + 4 sets) bytes (N = coordinates + base);
    a 2000-body chain asked for 59.7 GiB here before (issue 22 item 9)."""
    from biodyn._validation import check_memory

    check_memory(
        8.0 * n * n * (n_elements + 4 * sets),
        None,
        f"the M, C, K matrices of {name} ({n_elements} elements, {n} coordinates, {sets} sets)",
        "use a model with fewer bodies or fewer parameter sets at once",
    )
