import os
import sys
from dataclasses import dataclass
from typing import Any, Iterable, TextIO, Union

@dataclass
class IndexResult:
    indexed: int
    kept: int
    failed: list[tuple[str, str]]
    seconds: float

def index(paths: Union[str, os.PathLike, Iterable[Union[str, os.PathLike]]], database_dir: Union[str, os.PathLike],
          client: Any = None, *, progress: Union[TextIO, None] = ..., compact: bool = False, **parameters: Any) -> IndexResult: ...
