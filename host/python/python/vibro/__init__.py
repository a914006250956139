"""vibro: the stationary response of the noisy vibro-impact Duffing oscillator.

The oscillator ``x'' + eps*b x' + a x + eps*c x^3 = sqrt(eps) f xi(t)`` with a rigid stop
at ``x = 0`` and restitution ``r`` (``v -> -r v`` at every impact), under Gaussian white
noise ``xi``. This package is a thin layer over vibro's Rust library: every number is
the one ``vibro`` prints on the command line for the same settings, bit for bit.

- :func:`pdf` and :func:`stats`: an averaged theory (``paper``, ``corrected``, ...) or the
  exact stationary law (``theory="exact"``, a Fokker-Planck solver), as NumPy arrays;
- :func:`simulate`: a Monte Carlo of the impacting system itself, on all cores, with
  the GIL released (Ctrl-C interrupts it);
- :func:`compare`: a Monte Carlo and a theory side by side;
- :class:`Model`: the parameters validated once, for many evaluations.

Example::

    >>> import numpy as np, vibro
    >>> h = np.linspace(0.0, 1.0, 5)
    >>> p = vibro.pdf("energy", h, r=0.9)
    >>> p.shape
    (5,)

Bad input raises :class:`ValueError` naming the keyword argument and its allowed range; a run that turned unstable raises
:class:`UnstableError`, a solver that did not converge :class:`NotConvergedError`.
Warnings about a theory's or a run's validity are issued as :class:`VibroWarning`.
"""

from __future__ import annotations

import json
import warnings
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import NotConvergedError, UnstableError, VibroError

__all__ = [
    "Model",
    "NotConvergedError",
    "UnstableError",
    "VibroError",
    "VibroWarning",
    "compare",
    "pdf",
    "simulate",
    "stats",
    "__version__",
]

__version__: str = _native.__version__


class VibroWarning(UserWarning):
    """A warning vibro gives about a theory's or a run's validity (the command line's
    ``warning:`` lines)."""


def _record(result) -> Dict[str, Any]:
    """The library's JSON record (the command line's, bit for bit) as dicts of arrays,
    its warnings issued."""
    out, notes = result
    _warn(notes)
    return _arrays(json.loads(out))


def _warn(notes: Iterable[str]) -> None:
    for note in notes:
        warnings.warn(note, VibroWarning, stacklevel=3)


def _numeric(items: list) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in items)


def _arrays(value: Any) -> Any:
    """The command line's JSON with every list of numbers (and list of equal-length
    lists of numbers) as a NumPy array: int64 for counts, float64 otherwise."""
    if isinstance(value, dict):
        return {k: _arrays(v) for k, v in value.items()}
    if isinstance(value, list) and value:
        if _numeric(value):
            ints = all(isinstance(v, int) for v in value)
            return np.array(value, dtype=np.int64 if ints else np.float64)
        if all(isinstance(v, list) and _numeric(v) for v in value):
            if len({len(v) for v in value}) == 1:
                ints = all(isinstance(x, int) for v in value for x in v)
                return np.array(value, dtype=np.int64 if ints else np.float64)
        return [_arrays(v) for v in value]
    return value


def _position(x: Optional[float]) -> Optional[float]:
    return None if x is None else float(x)


def _model(a, b, c, f, r, eps, stop=0.0, upper_stop=None, upper_r=None) -> tuple:
    """The model as the native layer takes it: the six numbers and the stops."""
    numbers = [float(v) for v in (a, b, c, f, r, eps)]
    return (numbers, _position(stop), _position(upper_stop), _position(upper_r))


def _model_settings(a, b, c, f, r, eps, stop=0.0, upper_stop=None, upper_r=None) -> Dict[str, Any]:
    return {
        "a": a, "b": b, "c": c, "f": f, "r": r, "eps": eps,
        "stop": stop, "upper_stop": upper_stop, "upper_r": upper_r,
    }


class Model:
    """The model ``(a, b, c, f, r, eps)``, its scene and a theory, validated once.

    The scene: ``stop``, the lower stop's position (default 0, the paper's; ``None``
    for no lower stop), ``upper_stop`` (default ``None``) and ``upper_r``, the upper
    stop's restitution (default ``r``); ``a <= 0`` with ``c > 0`` is the double well.

    ``theory`` is one of ``paper``, ``corrected`` (the default, as on the command
    line: the averaged theory closest to the exact law), ``linear-exact``,
    ``calibrated`` or ``exact`` (the impacting system's Fokker-Planck equation, solved
    to the relative tolerance ``tol``, default 1e-3, on first use and kept).

    Example::

        >>> import numpy as np, vibro
        >>> m = vibro.Model(r=0.7, theory="paper")
        >>> m.pdf("displacement", np.array([0.0, 0.5, 1.0])).shape
        (3,)
        >>> s = m.stats()
        >>> round(s["mean_energy"], 6), round(s["impact_rate"], 4)
        (0.024868, 0.3184)
    """

    def __init__(
        self,
        *,
        a: float = 1.0,
        b: float = 1.0,
        c: float = 1.0,
        f: float = 1.0,
        r: float = 0.9,
        eps: float = 0.01,
    stop: Optional[float] = 0.0,
    upper_stop: Optional[float] = None,
    upper_r: Optional[float] = None,
        theory: str = "corrected",
        tol: Optional[float] = None,
    ) -> None:
        self._settings = _model_settings(a, b, c, f, r, eps, stop, upper_stop, upper_r)
        self.theory = theory
        self.tol = tol
        self._law = _native.Law(_model(a, b, c, f, r, eps, stop, upper_stop, upper_r), theory, tol)
        # The warnings of vibro pdf for this model and theory, once.
        _warn(self._law.warnings)

    def __repr__(self) -> str:
        s = ", ".join(f"{k}={v!r}" for k, v in self._settings.items())
        return f"Model({s}, theory={self.theory!r})"

    @property
    def params(self) -> Dict[str, float]:
        """The parameters and their effective values (``b_eff = eps b``, ...)."""
        return json.loads(self._law.params_json())

    def pdf(self, kind: str, x: Union[Sequence[float], np.ndarray]) -> np.ndarray:
        """The stationary density ``kind`` (``energy``, ``displacement``, ``velocity`` or
        ``joint``) at the points ``x``: a float64 array of ``x``'s shape (``joint``:
        ``x`` of shape ``(n, 2)`` holding ``(x1, x2)`` pairs, result of shape ``(n,)``).

        Example::

            >>> import vibro
            >>> vibro.Model().pdf("joint", [[0.1, 0.0], [0.2, -0.1]]).shape
            (2,)
        """
        points = np.ascontiguousarray(x, dtype=np.float64)
        if kind == "joint":
            if points.ndim != 2 or points.shape[1] != 2:
                raise ValueError(
                    f"x: the joint density takes points of shape (n, 2), not {points.shape}"
                )
        values, warnings = self._law.pdf(kind, points)
        _warn(warnings)
        return values

    def stats(self, *, impact_speeds: Optional[Sequence[float]] = None) -> Dict[str, Any]:
        """As :func:`stats`, for this model and theory."""
        settings = dict(self._settings, theory=self.theory, tol=self.tol)
        return stats(**settings, impact_speeds=impact_speeds)

    def simulate(self, **run: Any) -> Dict[str, Any]:
        """As :func:`simulate`, for this model (the keyword arguments are the run's)."""
        return simulate(**self._settings, **run)

    def compare(self, **run: Any) -> Dict[str, Any]:
        """As :func:`compare`, for this model and theory."""
        return compare(**self._settings, theory=self.theory, exact_tol=self.tol, **run)


def pdf(
    kind: str,
    x: Union[Sequence[float], np.ndarray],
    *,
    a: float = 1.0,
    b: float = 1.0,
    c: float = 1.0,
    f: float = 1.0,
    r: float = 0.9,
    eps: float = 0.01,
    stop: Optional[float] = 0.0,
    upper_stop: Optional[float] = None,
    upper_r: Optional[float] = None,
    theory: str = "corrected",
    tol: Optional[float] = None,
) -> np.ndarray:
    """The stationary density ``kind`` at the points ``x``, as ``vibro pdf KIND --at``.

    ``kind``: ``energy`` (``p(H)``, ``x >= 0``), ``displacement`` (``p_X1``, ``x >= 0``),
    ``velocity`` (``p_X2``) or ``joint`` (``p(x1, x2)``, ``x`` of shape ``(n, 2)``).
    Returns a float64 array (shape ``x.shape``; ``(n,)`` for ``joint``). The model
    and ``theory`` as :class:`Model`.

    Example (the energy density at r = 0.5, as in the paper's Fig. 1)::

        >>> import numpy as np, vibro
        >>> h = np.linspace(0.0, 0.5, 101)
        >>> p = vibro.pdf("energy", h, r=0.5, theory="paper")
        >>> bool(np.all(p >= 0))
        True
    """
    model = Model(
        a=a, b=b, c=c, f=f, r=r, eps=eps,
        stop=stop, upper_stop=upper_stop, upper_r=upper_r, theory=theory, tol=tol,
    )
    return model.pdf(kind, x)


def stats(
    *,
    a: float = 1.0,
    b: float = 1.0,
    c: float = 1.0,
    f: float = 1.0,
    r: float = 0.9,
    eps: float = 0.01,
    stop: Optional[float] = 0.0,
    upper_stop: Optional[float] = None,
    upper_r: Optional[float] = None,
    theory: str = "corrected",
    tol: Optional[float] = None,
    impact_speeds: Optional[Sequence[float]] = None,
) -> Dict[str, Any]:
    """The stationary moments and impact statistics: the dict of ``vibro stats --format
    json`` (``mean_energy``, ``mean_displacement``, ``velocity_variance``,
    ``impact_rate``, ``impacts``, ...; with ``theory="exact"`` also ``error_estimate``
    and ``solver``).

    Example::

        >>> import vibro
        >>> s = vibro.stats(r=0.9, theory="exact")
        >>> s["mean_energy"] > 0 and s["error_bound"]["mean_energy"] == 1e-3
        True
    """
    speeds = None if impact_speeds is None else [float(u) for u in impact_speeds]
    return _record(_native.stats(_model(a, b, c, f, r, eps, stop, upper_stop, upper_r), theory, tol, speeds))


def _run_settings(**run: Any) -> Dict[str, Any]:
    """The Monte Carlo keyword arguments as the native layer takes them."""
    for name in ("paths", "seed", "bins", "joint_bins", "threads"):
        value = run[name]
        if isinstance(value, bool) or not (value is None or isinstance(value, (int, np.integer))):
            raise TypeError(f"{name} must be a whole number, not {value!r}")
    every = run["sample_every"]
    run["sample_every"] = None if every == "auto" else every
    path_range = run["path_range"]
    if path_range is not None:
        path_range = (path_range.start, path_range.stop) if isinstance(path_range, range) else tuple(path_range)
    run["path_range"] = path_range
    if run["outputs"] is not None:
        run["outputs"] = [str(o) for o in run["outputs"]]
    if run["impact_speeds"] is not None:
        run["impact_speeds"] = [float(u) for u in run["impact_speeds"]]
    for name in ("dt", "burn", "time", "stick", "range"):
        run[name] = float(run[name])
    return run


def simulate(
    *,
    a: float = 1.0,
    b: float = 1.0,
    c: float = 1.0,
    f: float = 1.0,
    r: float = 0.9,
    eps: float = 0.01,
    stop: Optional[float] = 0.0,
    upper_stop: Optional[float] = None,
    upper_r: Optional[float] = None,
    scheme: str = "splitting",
    dt: float = 0.01,
    paths: int = 200,
    burn: float = 300.0,
    time: float = 2000.0,
    seed: int = 1,
    threads: Optional[int] = None,
    bins: int = 100,
    joint_bins: int = 0,
    tol: Optional[float] = None,
    outputs: Optional[Sequence[str]] = None,
    stick: float = 0.1,
    sample_every: Union[int, str] = "auto",
    range: float = 8.0,
    impact_speeds: Optional[Sequence[float]] = None,
    path_range: Optional[Any] = None,
    progress: bool = False,
) -> Dict[str, Any]:
    """A Monte Carlo of the impacting system: the dict of ``vibro simulate --format
    json`` for the same settings, bit for bit, with every histogram's ``edges``,
    ``density`` and ``counts`` and every per-path table as NumPy arrays. Scalars come
    with their standard errors: ``result["mean_energy"]["value"]``, ``["stderr"]``.

    ``scheme``: ``splitting`` (second order, exact impacts), ``splitting-3pt`` or
    ``euler``; ``tol``: choose ``dt`` and ``time`` so that |bias| + 2 se of the mean
    energy is at most ``tol`` times it; ``outputs``: what to compute (``mean_energy``,
    ``impact_rate``, ``moments``, ``histograms`` or single histograms, ``joint``,
    ``paths``), everything by default; ``path_range``: ``range(start, end)`` runs only
    those paths of the study (as ``--path-range``). The run uses ``threads`` cores (all
    by default) with the GIL released; Ctrl-C stops it (``KeyboardInterrupt``).

    Example::

        >>> import vibro
        >>> run = vibro.simulate(paths=8, time=200.0, outputs=["mean_energy"])
        >>> run["mean_energy"]["stderr"] > 0
        True
    """
    run = _run_settings(
        scheme=scheme, dt=dt, tol=tol, paths=paths, burn=burn, time=time,
        seed=seed, threads=threads, bins=bins, joint_bins=joint_bins,
        path_range=path_range, sample_every=sample_every, stick=stick,
        outputs=outputs, progress=progress, range=range,
        impact_speeds=impact_speeds,
    )
    return _record(_native.simulate(_model(a, b, c, f, r, eps, stop, upper_stop, upper_r), run))


def compare(
    *,
    a: float = 1.0,
    b: float = 1.0,
    c: float = 1.0,
    f: float = 1.0,
    r: float = 0.9,
    eps: float = 0.01,
    stop: Optional[float] = 0.0,
    upper_stop: Optional[float] = None,
    upper_r: Optional[float] = None,
    theory: str = "corrected",
    exact_tol: Optional[float] = None,
    scheme: str = "splitting",
    dt: float = 0.01,
    paths: int = 200,
    burn: float = 300.0,
    time: float = 2000.0,
    seed: int = 1,
    threads: Optional[int] = None,
    bins: int = 100,
    tol: Optional[float] = None,
    outputs: Optional[Sequence[str]] = None,
    stick: float = 0.1,
    sample_every: Union[int, str] = "auto",
    range: float = 8.0,
    impact_speeds: Optional[Sequence[float]] = None,
    progress: bool = False,
) -> Dict[str, Any]:
    """A Monte Carlo and a theory side by side: the dict of ``vibro compare --format
    json`` (per quantity the simulated value with its standard error, the theory's,
    and their difference), with the settings of :func:`simulate`. ``exact_tol`` is the
    exact solver's relative tolerance (``theory="exact"``; default ``1e-4``), ``tol``
    the Monte Carlo's, as in the command line.

    Example::

        >>> import vibro
        >>> c = vibro.compare(paths=8, time=200.0, theory="paper")
        >>> "mean_energy" in c
        True
    """
    run = _run_settings(
        scheme=scheme, dt=dt, tol=tol, paths=paths, burn=burn, time=time,
        seed=seed, threads=threads, bins=bins, joint_bins=0, path_range=None,
        sample_every=sample_every, stick=stick, outputs=outputs, progress=progress,
        range=range, impact_speeds=impact_speeds,
    )
    return _record(_native.compare(_model(a, b, c, f, r, eps, stop, upper_stop, upper_r), theory, run, exact_tol))
