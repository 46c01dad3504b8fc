"""Type stubs of the isph extension module (adapters/isph-python/src/lib.rs)."""

from collections.abc import Mapping, Sequence
from typing import Union

import numpy as np
import numpy.typing as npt

__version__: str

_Value = Union[bool, int, float, str, Sequence[Union[bool, int, float, str]]]
_Vec3 = tuple[float, float, float]

class IsphError(Exception):
    """An error of the component; after a failed `do_step` it is back at the step's start."""

class CaseError(IsphError):
    """A case (or override) that does not parse or validate; names the key and line."""

class Component:
    """A case's solver, stepped by the caller (see the package docstring)."""

    @staticmethod
    def from_file(path: str, set: Mapping[str, _Value] | None = None) -> Component:
        """Load a case file; `set` maps dotted keys to values, as `isph run --set`."""
    @staticmethod
    def from_toml(text: str, set: Mapping[str, _Value] | None = None) -> Component:
        """Load a case from TOML text, with optional overrides."""
    def initialize(self) -> None:
        """Set up particles and plugins; the outputs are then those of t = 0."""
    def do_step(self, t: float, h: float) -> None:
        """Advance from `t` (the current time, s) to `t + h`; releases the GIL."""
    def terminate(self) -> None:
        """End the run; later calls raise `IsphError`."""
    @property
    def time(self) -> float:
        """Simulated time (s)."""
    @property
    def dimension(self) -> int:
        """2 or 3."""
    @property
    def probes(self) -> dict[str, float]:
        """Probe values after the last step, name -> value (SI)."""
    @property
    def probe_units(self) -> dict[str, str]:
        """Probe units by name."""
    @property
    def bodies(self) -> list[str]:
        """Solid body names, tank first."""
    def body_load(self, name: str) -> tuple[_Vec3, _Vec3]:
        """(force, moment) on a body in the last sub-step; moment about its reference point."""
    def body_mean_load(self, name: str) -> tuple[_Vec3, _Vec3]:
        """(force, moment) averaged over the last `do_step` (impulse / h)."""
    def set_body_motion(
        self,
        name: str,
        position: _Vec3,
        orientation: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
        velocity: _Vec3 = (0.0, 0.0, 0.0),
        angular_velocity: _Vec3 = (0.0, 0.0, 0.0),
    ) -> None:
        """Prescribe a movable body's pose at the next step's start and its velocities."""
    def free_surface(
        self,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(positions, velocities) of the free-surface particles, each of shape (N, 3)."""
    def save_state(self) -> bytes:
        """The whole state (versioned, tied to the case)."""
    def restore_state(self, state: bytes) -> None:
        """Restore a state from `save_state`; nothing changes on an error."""
