"""Types of the Rust extension module; the package's own functions carry theirs inline
(`py.typed`)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class VibroError(RuntimeError): ...
class UnstableError(VibroError): ...
class NotConvergedError(VibroError): ...

# The six numbers (a, b, c, f, r, eps) and the stops: (stop, upper_stop, upper_r).
Scene = Tuple[Sequence[float], Optional[float], Optional[float], Optional[float]]


def stats(
    params: Scene, theory: str,
    tol: Optional[float] = None, impact_speeds: Optional[Sequence[float]] = None,
) -> Tuple[str, List[str]]:
    """The record of `vibro stats` as JSON text, and its warnings (GIL released)."""

def simulate(params: Scene, run: Dict[str, Any]) -> Tuple[str, List[str]]:
    """The record of `vibro simulate` for the model `(a, b, c, f, r, eps)` and the
    settings `run`, and its warnings."""

def compare(
    params: Scene, theory: str, run: Dict[str, Any],
) -> Tuple[str, List[str]]:
    """The record of `vibro compare` for the settings `run`, and its warnings."""

class Law:
    def __init__(
        self, params: Scene, theory: str, tol: Optional[float] = None,
    ) -> None: ...
    @property
    def warnings(self) -> List[str]: ...
    def pdf(self, kind: str, points: npt.NDArray[np.float64]) -> Tuple[npt.NDArray[np.float64], List[str]]: ...
    def params_json(self) -> str: ...
