"""What the output module hands every output driver per output cycle."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(slots=True)
class OutputCommand:
    """One output cycle, as the output module hands it to every driver.

    Attributes:
        timestamp_us: emulator time of the cycle (µs).
        values: per group prefix, the channel values in the group's units (NaN = disarmed).
        stop_motors: motors must not turn (disarmed, kill, lockdown) — in every group.
        stop_by_group: per group, overrides ``stop_motors`` (a group under actuator test runs
            its motors while the others stay stopped).
        armed: the vehicle is armed.
        motors: normalised motor commands after gating, [-1, 1], NaN = stopped (for ``sim://``).
        servos: normalised servo commands after gating, NaN = disarmed.
    """

    timestamp_us: int
    values: dict[str, tuple[float, ...]] = field(default_factory=dict)
    stop_motors: bool = True
    armed: bool = False
    motors: tuple[float, ...] = ()
    servos: tuple[float, ...] = ()
    stop_by_group: dict[str, bool] = field(default_factory=dict)
