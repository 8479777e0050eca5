# Type stubs of the compiled part wetdem._wetdem (python/bindings/module.cpp; docs/python.md).
import os
from typing import Any, Callable, Optional, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_Value = Union[bool, int, float, str]

__version__: str


class InputError(ValueError):
    """Bad input (config key or value, file, a refused write): the message names it."""


class RuntimeError(RuntimeError):  # noqa: A001
    """The run failed (numerical health check, I/O)."""


class HealthError(RuntimeError):
    """A numerical health check failed."""


class Simulation:
    """A wetdem simulation, built as `wetdem run [config] --set key=value ...` builds it."""

    def __init__(self, config: Optional[_Path] = None, overrides: dict[str, _Value] = ..., threads: int = 1) -> None: ...
    @staticmethod
    def from_run(dir: _Path, config: Optional[_Path] = None, overrides: dict[str, _Value] = ...,
                 threads: int = 1) -> "Simulation":
        """A new run at step 0 from the last state of the run in `dir`, as `wetdem run --from DIR`."""
    @staticmethod
    def from_arrays(x: npt.ArrayLike, y: npt.ArrayLike, d: npt.ArrayLike, vx: Optional[npt.ArrayLike] = None,
                    vy: Optional[npt.ArrayLike] = None, omega: Optional[npt.ArrayLike] = None,
                    group: Optional[npt.ArrayLike] = None, path: Optional[_Path] = None,
                    config: Optional[_Path] = None, overrides: Optional[dict[str, _Value]] = None,
                    threads: int = 1) -> "Simulation":
        """A `particles` scenario of these disks (wetdem/__init__.py: written as its particle file)."""
    def step(self, n: int = 1) -> int:
        """Advance up to n steps (fewer if the run finishes); returns the steps done."""
    def run(self, out_dir: _Path = "out", quiet: bool = True,
            callback: Optional[Callable[["Simulation"], Optional[bool]]] = None, every: int = 1000) -> int:
        """Run from step 0 to the end with every output of `wetdem run`; 0, or 3 when the callback stopped it."""
    def save(self, path: _Path) -> None:
        """Write the complete state to a checkpoint file."""
    def load(self, path: _Path) -> None:
        """Overwrite the state from a checkpoint of a Simulation with the same particles and scenario."""
    def sync(self) -> None:
        """Check (and apply) now what was written into the writable views."""
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def step_count(self) -> int: ...
    @property
    def finished(self) -> bool: ...
    @property
    def phase(self) -> str: ...
    @property
    def cycle(self) -> int: ...
    @property
    def alpha(self) -> float: ...
    @property
    def n_system(self) -> int: ...
    @property
    def particles(self) -> dict[str, npt.NDArray[Any]]:
        """Views over the particle arrays: x, y, vx, vy, omega writeable; d, m, id, group, wall, fx, fy, torque read-only."""
    @property
    def contacts(self) -> dict[str, npt.NDArray[Any]]: ...
    @property
    def ledger(self) -> dict[str, float]: ...
    @property
    def stored(self) -> dict[str, float]: ...
    @property
    def pressures(self) -> dict[str, float]: ...
    @property
    def stress(self) -> dict[str, float]: ...
    @property
    def state_hash(self) -> int: ...
    threads: int
    @property
    def domain(self) -> dict[str, Union[bool, float]]: ...
    @property
    def config_toml(self) -> str: ...
    def _buffer_addresses(self) -> dict[str, int]: ...


def group_names() -> list[str]: ...
