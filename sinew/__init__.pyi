# Type stubs of the sinew package (sinew/__init__.py); array shapes are in the docstrings there.
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Path = Union[str, os.PathLike]

class InputError(ValueError): ...
class SinewWarning(UserWarning): ...

class Model:
    source: str
    name: str
    coordinates: List[str]
    muscles: List[str]
    segments: List[str]
    rotational: List[bool]
    def __init__(self, name_or_path: Path) -> None: ...
    @property
    def default_q(self) -> np.ndarray: ...
    @property
    def nq(self) -> int: ...
    @property
    def nm(self) -> int: ...
    def lengths(self, q: ArrayLike) -> np.ndarray: ...
    def moment_arms(self, q: ArrayLike) -> np.ndarray: ...
    def inverse_dynamics(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        qdd: ArrayLike,
        loads: Sequence[Tuple[str, ArrayLike, ArrayLike, ArrayLike]] = ...,
    ) -> np.ndarray: ...

class Table:
    name: str
    time: np.ndarray
    values: np.ndarray
    labels: List[str]
    in_degrees: bool
    def __getitem__(self, label: str) -> np.ndarray: ...
    def to_dict(self) -> Dict[str, np.ndarray]: ...
    @property
    def shape(self) -> Tuple[int, int]: ...

def read_sto(path: Path) -> Table: ...

class Result:
    command: str
    out: str
    exit_code: int
    log: str
    warnings: List[str]
    tables: Dict[str, Table]
    summary: Dict[str, Any]
    @property
    def ok(self) -> bool: ...
    def __getattr__(self, name: str) -> Table: ...

class Trial:
    path: str
    def __init__(self, path: Path) -> None: ...
    @classmethod
    def from_arrays(
        cls,
        model: Model,
        time: ArrayLike,
        q: ArrayLike,
        loads: Sequence[Mapping[str, Any]] = ...,
        emg: Optional[ArrayLike] = ...,
        emg_channels: Optional[Mapping[str, Union[str, Sequence[str]]]] = ...,
        emg_time: Optional[ArrayLike] = ...,
        name: str = ...,
        folder: Optional[Path] = ...,
    ) -> Trial: ...

ModelArg = Union[Model, Path]
TrialArg = Union[Trial, Path]
SolutionArg = Union[Result, Path]

def solve(model: ModelArg, trial: TrialArg, out: Optional[Path] = ..., **options: Any) -> Result: ...
def impedance(model: ModelArg, trial: TrialArg, out: Optional[Path] = ..., **options: Any) -> Result: ...
def optimal_control(
    model: ModelArg, trial: TrialArg, out: Optional[Path] = ..., **options: Any
) -> Result: ...
def reconstruct(
    model: ModelArg, trial: TrialArg, solution: SolutionArg, out: Optional[Path] = ..., **options: Any
) -> Result: ...
def compare_emg(
    model: ModelArg, trial: TrialArg, solution: SolutionArg, out: Optional[Path] = ..., **options: Any
) -> Result: ...
