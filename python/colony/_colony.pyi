"""Type stubs of the compiled engine module (python/src/lib.rs)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

VERSION: str

class ConfigError(ValueError): ...
class TrajectoryError(ValueError): ...
class BlowUpError(RuntimeError): ...

class Engine:
    @staticmethod
    def from_toml(text: str, path: Optional[str] = None) -> "Engine": ...
    @staticmethod
    def from_gsd(path: str, frame: int = -1, config: Optional[str] = None) -> "Engine": ...
    @property
    def step(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def cells(self) -> int: ...
    @property
    def particles(self) -> int: ...
    @property
    def generation(self) -> int: ...
    @property
    def total_steps(self) -> int: ...
    @property
    def config_toml(self) -> str: ...
    @property
    def params_json(self) -> str: ...
    def advance(self, n: int) -> Tuple[int, int]: ...
    def run_dir(
        self,
        out: str,
        total: int,
        every: Optional[int] = None,
        check_every: int = 100,
        callback: Optional[Callable[[Dict[str, Any]], Any]] = None,
        callback_every: int = 0,
        progress: Optional[Callable[[int, int, int], Any]] = None,
        force: bool = False,
    ) -> Tuple[str, List[str]]: ...
    def arrays(self) -> Dict[str, Any]: ...
    def set_state(self, d: Dict[str, Any]) -> None: ...
    def per_particle_virial(self) -> np.ndarray: ...
    def potential_energy(self) -> float: ...
    def kinetic_temperature(self) -> float: ...
    def virial(self) -> Tuple[List[float], Optional[float]]: ...

def read_frame(path: str, frame: int = -1) -> Dict[str, Any]: ...
def n_frames(path: str) -> int: ...
def analyze(
    input: str,
    out: Optional[str] = None,
    plots: bool = False,
    start: Optional[int] = None,
    stop: Optional[int] = None,
    stride: int = 1,
) -> Tuple[str, List[str]]: ...
def locate(input: str) -> Tuple[str, str]: ...
def theory_predict(
    p_h: float,
    rho: float,
    kappa: float,
    gamma: float,
    k_a: float,
    v0: float = 0.0,
    p_h_error: Optional[float] = None,
    rho_error: Optional[float] = None,
    kappa_error: Optional[float] = None,
    speed: Optional[Tuple[float, float]] = None,
    dk_dx: Optional[float] = None,
    x0: Optional[float] = None,
    dx: Optional[float] = None,
    depth: Optional[float] = None,
    points: int = 401,
    label: str = "python",
) -> Tuple[str, Dict[str, np.ndarray], Dict[str, np.ndarray]]: ...

def bulk_measure(
    text: str,
    g: list[float],
    epsilon: list[float],
    v0: list[float],
    out: Optional[str],
    threads: int,
) -> list[str]: ...
