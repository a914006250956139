"""Types of the Rust extension module; the package's own functions carry theirs inline
(`py.typed`)."""

from typing import List, Optional, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class VibroError(RuntimeError): ...
class UnstableError(VibroError): ...
class NotConvergedError(VibroError): ...

def run(argv: List[str]) -> Tuple[str, List[str]]:
    """Runs the `vibro` command line `argv` (without the program name), with the GIL
    released; returns its standard output and its warnings."""

class Law:
    def __init__(
        self,
        a: float,
        b: float,
        c: float,
        f: float,
        r: float,
        eps: float,
        theory: str,
        tol: Optional[float] = None,
    ) -> None: ...
    @property
    def warnings(self) -> List[str]: ...
    def pdf(self, kind: str, points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def params_json(self) -> str: ...
