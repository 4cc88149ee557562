"""Monte Carlo studies of several parameter sets: :class:`MonteCarloSets`.

``monte_carlo(model, ["alpha", "beta"], n=200, seed=1)`` runs one study per set, every set with
the same seed, so with the same draws (common random numbers: the relative multipliers of the
varied parameters are the same for every set, and a difference between the sets' envelopes
is the sets', not the sampling's). The result is a batch like every other analysis' batch:
``mc.set_names``, ``mc["alpha"]`` (a :class:`MonteCarloResult`), ``mc.items()``,
``mc.sel(set="beta")``, a tidy ``to_pandas()`` whose rows say their set in ``nominal_set``
(``set`` and ``set_name`` stay the draw, as in one study's table), ``to_xarray()`` with a
``set`` dimension, and ``plot()`` overlaying the sets' envelopes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from biodyn.errors import BiodynError
from biodyn.results import BatchMixin, ResultMixin, require_pandas, require_xarray
from biodyn.uncertainty.mc_result import MonteCarloResult

__all__ = ["MonteCarloSets"]


@dataclass(frozen=True, repr=False, eq=False)
class MonteCarloSets(BatchMixin, ResultMixin):
    """One :class:`MonteCarloResult` per parameter set, by name.

    Attributes
    ----------
    results : tuple of MonteCarloResult
        In the order the sets were given.
    set_names : tuple of str
        Their names (``mc["alpha"]``).
    """

    results: tuple[MonteCarloResult, ...]
    set_names: tuple[str, ...]

    def __post_init__(self) -> None:
        if len(self.results) != len(self.set_names) or not self.results:
            raise BiodynError(
                f"MonteCarloSets needs one name per study; got {len(self.results)} studies "
                f"and {len(self.set_names)} names"
            )

    @property
    def is_batch(self) -> bool:
        """Always True: several sets."""
        return True

    @property
    def model_name(self) -> str:
        """The model of the studies."""
        return self.results[0].model_name

    def _n_sets(self) -> int | None:
        return len(self.results)

    def _take(self, index: Any) -> Any:
        if isinstance(index, slice):
            return MonteCarloSets(self.results[index], self.set_names[index])
        if isinstance(index, np.ndarray):
            idx = [int(i) for i in index]
            return MonteCarloSets(
                tuple(self.results[i] for i in idx), tuple(self.set_names[i] for i in idx)
            )
        return self.results[int(index)]

    def to_dict(self) -> dict[str, Any]:
        """One set's JSON: index the batch first (``mc["alpha"].to_dict()``)."""
        raise BiodynError(
            "to_dict needs a single parameter set; index the batch first: mc[0] or mc['alpha']"
        )

    def _title(self) -> str:
        return f"MonteCarloSets {self.model_name}"

    def _summary_rows(self) -> list[tuple[str, str]]:
        rows = [("parameter sets", ", ".join(self.set_names))]
        for name, mc in zip(self.set_names, self.results, strict=True):
            m, s = mc.cov["sd_over_mean"].overall("modulus")
            rows.append((name, f"{mc.n} draws, COV of |T| (SD/mean) {m:.3g} +/- {s:.3g}"))
        return rows

    def to_pandas(self) -> Any:
        """The studies' tables (:meth:`MonteCarloResult.to_pandas`) one after the other, a
        first column ``nominal_set`` naming each row's set; ``df.attrs["studies"]`` holds each
        study's attrs by set name. :meth:`from_pandas` inverts it."""
        pd = require_pandas()
        frames, studies = [], {}
        for name, mc in zip(self.set_names, self.results, strict=True):
            df = mc.to_pandas()
            studies[name] = dict(df.attrs)
            df.insert(0, "nominal_set", name)
            frames.append(df)
        out = pd.concat(frames, ignore_index=True)
        out.attrs = {"result": "MonteCarloSets", "set_names": list(self.set_names),
                     "studies": studies}  # fmt: skip
        return out

    @classmethod
    def from_pandas(cls, df: Any) -> MonteCarloSets:
        """The inverse of :meth:`to_pandas` (needs its attrs: pickle or
        :func:`biodyn.results.to_csv` / :func:`~biodyn.results.read_csv`)."""
        a = dict(df.attrs)
        if "studies" not in a or "set_names" not in a:
            raise BiodynError(
                "MonteCarloSets.from_pandas needs the attrs MonteCarloSets.to_pandas writes "
                "(studies, set_names); keep them (DataFrame.to_pickle, biodyn.results.to_csv)"
            )
        names = tuple(str(n) for n in a["set_names"])
        results = []
        for name in names:
            part = df[df["nominal_set"].astype(str) == name].drop(columns="nominal_set")
            part = part.reset_index(drop=True)
            part.attrs = dict(a["studies"][name])
            results.append(MonteCarloResult.from_pandas(part))
        return cls(tuple(results), names)

    def to_xarray(self) -> Any:
        """The studies' Datasets (:meth:`MonteCarloResult.to_xarray`) stacked along ``set``;
        the attrs the sets share are kept (a set's own ``label`` is the ``set`` coordinate)."""
        xr = require_xarray()
        pd = require_pandas()
        ds = xr.concat(
            [mc.to_xarray() for mc in self.results],
            dim=pd.Index(list(self.set_names), name="set"),
            combine_attrs="drop_conflicts",
        )
        ds.attrs["biodyn_result"] = "MonteCarloSets"
        return ds

    def plot(self, ax: Any = None, *, label: str = "", **kwargs: Any) -> Any:
        """Every set's nominal curves and 2.5-97.5 % envelope overlaid, one colour per set
        (:func:`biodyn.plots.fitting.plot_monte_carlo_compare`); with ``ax``, each set's
        nominal magnitudes on that axis. ``label`` prefixes the line labels, the other
        keywords (``log_frequency``...) go to the plot. Returns a
        :class:`~biodyn.plots.handle.Plot`."""
        from biodyn.plots.handle import as_plot

        prefix = f"{label} " if label else ""
        if ax is None:
            from biodyn.plots.fitting import plot_monte_carlo_compare

            return as_plot(plot_monte_carlo_compare(dict(self.items()), prefix=prefix, **kwargs))
        for name, mc in self.items():
            mc.nominal_response().plot(ax=ax, label=f"{prefix}{name}", **kwargs)
        ax.set_title(f"{self.model_name}: nominal of {', '.join(self.set_names)}")
        return as_plot(ax)
