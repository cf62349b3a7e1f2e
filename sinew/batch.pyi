# Type stubs of sinew.batch (sinew/batch.py).
from typing import Any, Dict, List, Optional, Sequence, Tuple

PARTIAL: str
ROW_FIELDS: List[str]

class SpecError(ValueError): ...

def load_spec(
    path: str, samples: Optional[int] = ..., seed: Optional[int] = ..., out: Optional[str] = ...
) -> Tuple[str, str, List[Dict[str, Any]]]: ...
def run_task(task: Dict[str, Any], retry_failed: bool = ...) -> Tuple[Dict[str, Any], bool]: ...
def run(
    spec: str,
    out: Optional[str] = ...,
    samples: Optional[int] = ...,
    seed: Optional[int] = ...,
    workers: int = ...,
    scheduler: Optional[str] = ...,
    retry_failed: bool = ...,
    progress: bool = ...,
) -> Tuple[List[Dict[str, Any]], float, int, str]: ...
def write_csv(path: str, rows: Sequence[Dict[str, Any]]) -> None: ...
def main(argv: Optional[Sequence[str]] = ...) -> int: ...
