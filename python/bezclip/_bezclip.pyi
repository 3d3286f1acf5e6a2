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

_F = npt.NDArray[np.float64]
_I = npt.NDArray[np.int64]
_B = npt.NDArray[np.bool_]
# distance, face, param, point, normal, tangent
_RayArrays = Tuple[_F, _I, _F, _F, _F, _B]
# hit, time, face, param, point, center, normal, clearance
_ContactArrays = Tuple[_B, _F, _I, _F, _F, _F, _F, _F]

class Model:
    """Surfaces (or curves of one dimension, or triangle meshes, or metaballs)
    given as FORMAT.md shape JSON texts."""

    def __init__(self, faces: List[str], tolerance: Optional[float] = None) -> None: ...
    @property
    def tolerance(self) -> float: ...
    @property
    def dim(self) -> int: ...
    @property
    def face_count(self) -> int: ...
    @property
    def is_surface(self) -> bool: ...
    @property
    def kind(self) -> str: ...
    def closest_points(
        self, points: npt.NDArray[np.float64], threads: int = 0
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(distance (N,), face (N,), param (N, 2), point (N, dim)); the GIL is released."""
    def sphere_touches(self, centers: npt.NDArray[np.float64], radii: npt.NDArray[np.float64], threads: int = 0) -> npt.NDArray[np.bool_]: ...
    def sphere_gaps(
        self, centers: npt.NDArray[np.float64], radii: npt.NDArray[np.float64], threads: int = 0
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.float64]]:
        """(distance, signed_distance, face, point); the GIL is released."""
    def raycasts(
        self, origins: _F, directions: _F, all_hits: bool = False, threads: int = 0
    ) -> Tuple[_B, _RayArrays, Optional[Tuple[_I, _RayArrays]]]:
        """(hit (N,), first-hit arrays, and with all_hits (offsets (N + 1,), every-hit arrays)); the GIL is released."""
    def first_contacts(
        self, paths: _F, radii: _F, weights: Optional[_F] = None, threads: int = 0
    ) -> _ContactArrays:
        """Bézier paths (N, K, dim): (hit, time, face, param, point, center, normal, clearance); the GIL is released."""
    def first_contacts_parabolas(
        self, starts: _F, velocities: _F, gravity: List[float], duration: float, radii: _F, threads: int = 0
    ) -> _ContactArrays:
        """Thrown balls: the arrays of first_contacts, time in [0, duration]; the GIL is released."""
