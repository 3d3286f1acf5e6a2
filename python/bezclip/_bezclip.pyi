"""Type stub of the compiled module bezclip._bezclip (crates/bezclip-py)."""

from typing import List, Optional, Tuple

import numpy as np
import numpy.typing as npt

MAX_DEGREE: int

def run_document(text: str, repeat: int = 1) -> str:
    """Checks and runs a FORMAT.md document (JSON text); the output document as JSON text.
    ValueError: one line per problem, each naming its place."""

def check_document(text: str) -> None:
    """Checks a FORMAT.md document; ValueError with every problem line."""

def clearance_report(text: str, clearance: Optional[float] = None) -> Tuple[str, str]:
    """The clearance report of every pair of shapes: (JSON text, table text)."""

class Model:
    """Surfaces (or curves of one dimension) given as FORMAT.md shape JSON texts."""

    def __init__(self, faces: List[str], tolerance: Optional[float] = None) -> None: ...
    @property
    def tolerance(self) -> float: ...
    @property
    def dim(self) -> int: ...
    @property
    def face_count(self) -> int: ...
    @property
    def is_surface(self) -> bool: ...
    def closest_points(
        self, points: npt.NDArray[np.float64], threads: int = 0
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(distance (N,), face (N,), param (N, 2), point (N, dim)); the GIL is released."""
    def sphere_touches(self, centers: npt.NDArray[np.float64], radii: npt.NDArray[np.float64], threads: int = 0) -> npt.NDArray[np.bool_]: ...
    def sphere_gaps(
        self, centers: npt.NDArray[np.float64], radii: npt.NDArray[np.float64], threads: int = 0
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.float64]]:
        """(distance, signed_distance, face, point); the GIL is released."""
