"""hil.startup: the runner composes the world and the vehicle type's apps (PX4's rc.*_apps)."""

import pytest

from hil.clock import LockstepClock
from hil.dynamics.bench import BenchVehicle
from hil.runner import SimulatedVehicle
from hil.startup import (
    AUTOPILOT_APPS,
    FW_APPS,
    MC_APPS,
    ROVER_APPS,
    StartContext,
    UnsupportedVehicleType,
    autopilot_apps,
    vehicle_type_from_params,
)


def names(vehicle: SimulatedVehicle) -> list[str]:
    return [m.name for m in vehicle.scheduler.modules]


def test_multicopter_tick_order_is_pxs_data_flow():
    v = SimulatedVehicle(LockstepClock())
    order = names(v)
    core = ["mavlink_rx", "mavlink_mission", "rc_update", "manual_control", "groundtruth",
            "battery_simulator", "ekf2", "land_detector", "commander", "flight_mode_manager",
            "mc_pos_control", "mc_att_control", "mc_rate_control", "control_allocator", "simulator",
            "mavlink_tx"]
    assert [n for n in order if n in core] == core
    sense = order[order.index("manual_control") + 1:order.index("ekf2")]
    assert sense == [m.name for m in v.world.sense_modules]
    assert order[order.index("control_allocator") + 1:order.index("mavlink_tx")] == ["simulator"]
    assert set(v.apps) == {a.attr for a in MC_APPS}
    assert v.position_control is v.apps["position_control"]
    assert v.dynamics.model is v.model and v.groundtruth.model is v.model
    v.close()


class FixedWingOnBench(BenchVehicle):
    vehicle_type = "fixedwing"


class RoverOnBench(BenchVehicle):
    vehicle_type = "rover"


def test_rover_starts_rc_rover_apps_with_the_airframes_rover_module():
    v = SimulatedVehicle(LockstepClock(), model=RoverOnBench(), vehicle_name="my_rover")
    order = names(v)
    core = ["ekf2", "land_detector", "commander", "navigator", "rover_differential", "simulator"]
    assert [n for n in order if n in core] == core
    assert "control_allocator" not in order and "flight_mode_manager" not in order
    assert set(v.apps) == {a.attr for a in ROVER_APPS}
    v.close()


def test_fixedwing_starts_rc_fw_apps_in_data_flow_order():
    v = SimulatedVehicle(LockstepClock(), model=FixedWingOnBench(), vehicle_name="my_plane")
    order = names(v)
    core = ["ekf2", "commander", "navigator", "fw_pos_control", "fw_att_control", "fw_rate_control",
            "control_allocator", "simulator"]
    assert [n for n in order if n in core] == core
    assert "flight_mode_manager" not in order and "mc_rate_control" not in order
    assert set(v.apps) == {a.attr for a in FW_APPS}
    v.close()


@pytest.mark.parametrize("cls, script", [(FixedWingOnBench, "rc.fw_apps")])
def test_types_without_controllers_are_refused_at_start(cls, script, monkeypatch):
    monkeypatch.setitem(AUTOPILOT_APPS, cls.vehicle_type, None)
    with pytest.raises(UnsupportedVehicleType, match=script) as exc:
        SimulatedVehicle(LockstepClock(), model=cls(), vehicle_name="my_plane")
    assert "my_plane" in str(exc.value) and "not started" in str(exc.value)


def test_unknown_type_is_refused():
    with pytest.raises(UnsupportedVehicleType, match="known types: multicopter, fixedwing, rover"):
        autopilot_apps("submarine")
    assert all(t in AUTOPILOT_APPS for t in ("multicopter", "fixedwing", "rover"))


class RecordingWorld:
    """A stand-in for an external-simulator bridge: no model, one module on each side."""

    def __init__(self, ctx: StartContext) -> None:
        self.ctx = ctx
        self.name = "recording world"
        self.vehicle_type = vehicle_type_from_params(ctx.params)
        self.model = None
        self.sense_modules = [Named("bridge_rx")]
        self.act_modules = [Named("bridge_tx")]
        self.closed = 0

    def close(self) -> None:
        self.closed += 1


class Named:
    rate_hz = 400.0

    def __init__(self, name: str) -> None:
        self.name = name
        self.updates = 0

    def update(self, now_us: int) -> None:
        self.updates += 1


def test_a_world_replaces_dynamics_groundtruth_and_battery():
    v = SimulatedVehicle(LockstepClock(), world=RecordingWorld)
    order = names(v)
    assert "simulator" not in order and "groundtruth" not in order
    assert order.index("bridge_rx") < order.index("ekf2")
    assert order.index("control_allocator") < order.index("bridge_tx") < order.index("mavlink_tx")
    assert v.model is None and v.dynamics is None
    v.run_for(0.01)
    assert v.world.sense_modules[0].updates == 4
    v.close()
    assert v.world.closed == 1


def test_model_and_world_are_exclusive():
    with pytest.raises(ValueError, match="not both"):
        SimulatedVehicle(LockstepClock(), model=BenchVehicle(), world=RecordingWorld)
