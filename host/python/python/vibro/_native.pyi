"""Types of the Rust extension module; the package's own functions carry theirs inline
(`py.typed`)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class VibroError(RuntimeError): ...
class UnstableError(VibroError): ...
class NotConvergedError(VibroError): ...

def stats(
    params: Sequence[float], theory: str,
    tol: Optional[float] = None, impact_speeds: Optional[Sequence[float]] = None,
) -> Tuple[str, List[str]]:
    """The record of `vibro stats` as JSON text, and its warnings (GIL released)."""

def simulate(params: Sequence[float], run: Dict[str, Any]) -> Tuple[str, List[str]]:
    """The record of `vibro simulate` for the model `(a, b, c, f, r, eps)` and the
    settings `run`, and its warnings."""

def compare(
    params: Sequence[float], theory: str, run: Dict[str, Any],
) -> Tuple[str, List[str]]:
    """The record of `vibro compare` for the settings `run`, and its warnings."""

class Law:
    def __init__(
        self, params: Sequence[float], theory: str, tol: Optional[float] = None,
    ) -> None: ...
    @property
    def warnings(self) -> List[str]: ...
    def pdf(self, kind: str, points: npt.NDArray[np.float64]) -> Tuple[npt.NDArray[np.float64], List[str]]: ...
    def params_json(self) -> str: ...
