"""Which modules a run starts, as PX4's start scripts choose them.

PX4's ``rcS`` starts the common apps (commander, ekf2, mavlink, ...) and then one vehicle-type
script: ``rc.mc_apps`` (control_allocator, mc_rate_control, mc_att_control,
mc_hover_thrust_estimator, flight_mode_manager, mc_pos_control, ``land_detector start
multicopter``), ``rc.fw_apps`` (control_allocator, fw_rate_control, fw_att_control, the fixed-wing
position/mode manager, airspeed_selector, ``land_detector start fixedwing``) or
``rc.rover_apps`` (control_allocator, the rover module of the airframe's steering type,
``land_detector start rover``). This module is that choice as data:

* :data:`AUTOPILOT_APPS` maps a vehicle type to its autopilot apps, **in tick order** (the
  scheduler runs them in the order listed; PX4 is event-driven, so its scripts' start order is
  not a data-flow order and is not copied). Vehicle types without controllers yet map to None and
  are refused by :func:`autopilot_apps` with :class:`UnsupportedVehicleType`.
* A :class:`World` is everything outside the autopilot: the built-in
  :class:`SimulatedWorld` (dynamics + ground truth + battery + sensor models) or, in its place,
  an external-simulator bridge. A world contributes ``sense_modules`` (run after the inputs,
  before the estimator: they publish what the vehicle senses) and ``act_modules`` (run after the
  allocator and the outputs: they consume ``actuator_motors`` / ``actuator_servos``).

The resulting tick order is that of :mod:`hil.runner`::

    inputs (mavlink_rx, mission, rc) → world.sense_modules → autopilot apps →
    (output) → world.act_modules → (esc_log) → extra → mavlink_tx → (param_autosave)

To add an autopilot app, add an :class:`App` to the type's tuple; to add a sensor model of the
built-in world, add a factory to :data:`SENSOR_MODULES`.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from fcu.airspeed_selector import AirspeedSelector
from fcu.allocation.module import ControlAllocator
from fcu.bus import Bus
from fcu.commander.commander import Commander
from fcu.commander.failure_detector import FailureDetector
from fcu.commander.failure_injector import FailureInjector
from fcu.control.fw.attitude_control import FixedwingAttitudeControl
from fcu.control.fw.position_control import FixedwingPositionControl
from fcu.control.fw.rate_control import FixedwingRateControl
from fcu.control.mc.attitude_control import MulticopterAttitudeControl
from fcu.control.mc.hover_thrust_estimator import MulticopterHoverThrustEstimator
from fcu.control.mc.position_control import MulticopterPositionControl
from fcu.control.mc.rate_control import MulticopterRateControl
from fcu.control.rover import rover_module_for
from fcu.estimator.module import EstimatorModule
from fcu.land_detector.fixedwing import FixedwingLandDetector
from fcu.land_detector.module import LandDetectorModule
from fcu.land_detector.rover import RoverLandDetector
from fcu.navigation.flight_mode_manager import FlightModeManager
from fcu.navigation.geofence import GeofenceModule
from fcu.navigation.navigator import Navigator
from fcu.params import Parameters
from hil.dynamics.base import VEHICLE_TYPES, VehicleModel
from hil.dynamics.module import DynamicsModule
from hil.failure_injection import sensor_failure_handlers
from hil.sensors.airspeed import airspeed_sensor_for
from hil.sensors.baro import BaroSimModule
from hil.sensors.battery import BatterySimulatorModule
from hil.sensors.gps import GpsSimModule
from hil.sensors.groundtruth import GroundTruthModule
from hil.sensors.imu import ImuSimModule
from hil.sensors.mag import MagSimModule

Module = Any
"""A scheduler module: ``name``, ``rate_hz`` and ``update(now_us)`` (see fcu.scheduler)."""


@dataclass(slots=True)
class StartContext:
    """What every factory gets: the run's bus, parameters, random source and home.

    Attributes:
        bus, params: the run's topic bus and parameter store.
        rng: the run's only random source (seeded from the config).
        home: (lat deg, lon deg, alt m AMSL) of the local origin.
        clock: the run's clock (a world may need it, e.g. a lockstep bridge).
    """

    bus: Bus
    params: Parameters
    rng: random.Random
    home: tuple[float, float, float]
    clock: Any = None


@dataclass(frozen=True, slots=True)
class App:
    """One autopilot app: ``attr`` is the :class:`hil.runner.SimulatedVehicle` attribute it is
    kept under (e.g. ``position_control``), ``factory`` builds it from the start context."""

    attr: str
    factory: Callable[[StartContext], Module]


ESTIMATOR = App("estimator", lambda c: EstimatorModule(c.bus, c.params, c.rng))
COMMANDER = App("commander", lambda c: Commander(c.bus, c.params))
FLIGHT_MODE_MANAGER = App("flight_mode_manager", lambda c: FlightModeManager(c.bus, c.params))
CONTROL_ALLOCATOR = App("control_allocator", lambda c: ControlAllocator(c.bus, c.params))

MC_APPS: tuple[App, ...] = (
    ESTIMATOR,
    App("land_detector", lambda c: LandDetectorModule(c.bus, c.params)),
    COMMANDER,
    App("failure_detector", lambda c: FailureDetector(c.bus, c.params)),
    FLIGHT_MODE_MANAGER,
    App("geofence", lambda c: GeofenceModule(c.bus, c.params)),
    App("hover_thrust_estimator", lambda c: MulticopterHoverThrustEstimator(c.bus, c.params)),
    App("position_control", lambda c: MulticopterPositionControl(c.bus, c.params)),
    App("attitude_control", lambda c: MulticopterAttitudeControl(c.bus, c.params)),
    App("rate_control", lambda c: MulticopterRateControl(c.bus, c.params)),
    CONTROL_ALLOCATOR,
)
"""rc.mc_apps (with the common ekf2 and commander), in tick order."""

ROVER_APPS: tuple[App, ...] = (
    ESTIMATOR,
    App("land_detector", lambda c: LandDetectorModule(c.bus, c.params, RoverLandDetector(c.params))),
    COMMANDER,
    App("failure_detector", lambda c: FailureDetector(c.bus, c.params)),
    App("navigator", lambda c: Navigator(c.bus, c.params)),
    App("geofence", lambda c: GeofenceModule(c.bus, c.params)),
    App("rover_control", lambda c: rover_module_for(c.params)(c.bus, c.params)),
)
"""rc.rover_apps in tick order: ``land_detector start rover``, the navigator (its
``position_setpoint_triplet`` drives Mission / RTL / Hold) and the rover module of the
airframe's steering type (by CA_AIRFRAME: 5 rover_ackermann, 6 rover_differential, 13
rover_mecanum), which publishes actuator_motors / actuator_servos itself (PX4's rovers run no
control_allocator)."""

FW_APPS: tuple[App, ...] = (
    ESTIMATOR,
    App("airspeed_selector", lambda c: AirspeedSelector(c.bus, c.params)),
    App("land_detector", lambda c: LandDetectorModule(c.bus, c.params,
                                                      detector=FixedwingLandDetector(c.params, c.bus))),
    COMMANDER,
    App("failure_detector", lambda c: FailureDetector(c.bus, c.params)),
    App("navigator", lambda c: Navigator(c.bus, c.params)),
    App("geofence", lambda c: GeofenceModule(c.bus, c.params)),
    App("position_control", lambda c: FixedwingPositionControl(c.bus, c.params)),
    App("attitude_control", lambda c: FixedwingAttitudeControl(c.bus, c.params)),
    App("rate_control", lambda c: FixedwingRateControl(c.bus, c.params)),
    CONTROL_ALLOCATOR,
)
"""rc.fw_apps in tick order: ekf2, airspeed_selector (before the land detector and TECS, which
read airspeed_validated), ``land_detector start fixedwing``, commander, failure_detector,
navigator, geofence, fw_pos_control, fw_att_control, fw_rate_control, control_allocator
(CA_AIRFRAME 1: motor + control surfaces)."""

AUTOPILOT_APPS: dict[str, tuple[App, ...] | None] = {
    "multicopter": MC_APPS,
    "fixedwing": FW_APPS,
    "rover": ROVER_APPS,
}
"""Vehicle type → its apps in tick order; None = no controllers for that type yet."""

_PX4_SCRIPT = {"multicopter": "rc.mc_apps", "fixedwing": "rc.fw_apps", "rover": "rc.rover_apps"}


class UnsupportedVehicleType(ValueError):
    """The vehicle's type has no autopilot apps in this emulator (yet)."""


def autopilot_apps(vehicle_type: str, vehicle_name: str = "") -> tuple[App, ...]:
    """The apps for ``vehicle_type`` ("multicopter" | "fixedwing" | "rover").

    Raises UnsupportedVehicleType for a known type without controllers and for an unknown type,
    naming the vehicle so the user knows which choice to change.
    """
    what = f"vehicle {vehicle_name!r}" if vehicle_name else "the vehicle"
    if vehicle_type not in AUTOPILOT_APPS:
        raise UnsupportedVehicleType(
            f"{what} has vehicle type {vehicle_type!r}; known types: {', '.join(VEHICLE_TYPES)}")
    apps = AUTOPILOT_APPS[vehicle_type]
    if apps is None:
        supported = ", ".join(t for t, a in AUTOPILOT_APPS.items() if a is not None)
        raise UnsupportedVehicleType(
            f"{what} is a {vehicle_type} model, but this emulator has no {vehicle_type} controllers "
            f"yet (PX4's {_PX4_SCRIPT[vehicle_type]}); it would fly half-working, so it is not "
            f"started. Supported vehicle types: {supported}")
    return apps


MAV_TYPE_VEHICLE_TYPE: dict[int, str] = {
    1: "fixedwing", 2: "multicopter", 3: "multicopter", 4: "multicopter", 10: "rover",
    13: "multicopter", 14: "multicopter", 15: "multicopter", 19: "fixedwing", 20: "fixedwing",
    21: "fixedwing", 22: "fixedwing", 23: "fixedwing", 24: "fixedwing", 25: "fixedwing",
}
"""MAV_TYPE → vehicle type (quad/coax/heli/hexa/octo/tricopter; fixed wing and VTOLs, whose
start script in PX4 is rc.vtol_apps — refused like fixed wing; ground rover)."""


def vehicle_type_from_params(params: Parameters) -> str:
    """The vehicle type the airframe declares through MAV_TYPE (for a world without a model,
    e.g. an external simulator); "multicopter" when MAV_TYPE is not declared or not listed."""
    mav_type = int(params["MAV_TYPE"]) if "MAV_TYPE" in params else 2
    return MAV_TYPE_VEHICLE_TYPE.get(mav_type, "multicopter")


class World(Protocol):
    """Everything outside the autopilot, as scheduler modules.

    Attributes:
        name: what the start banner calls it (e.g. ``simulated dynamics (sihsim_quadx)``).
        vehicle_type: "multicopter" | "fixedwing" | "rover": picks the autopilot apps.
        model: the simulated vehicle, or None when the world has none (an external simulator).
        sense_modules: run each tick after the inputs and before the estimator; they publish
            what the autopilot senses (ground truth, sensor topics, battery).
        act_modules: run each tick after the allocator and the output drivers; they read
            ``actuator_motors`` / ``actuator_servos`` / ``actuator_armed``.
    """

    name: str
    vehicle_type: str
    model: VehicleModel | None
    sense_modules: Sequence[Module]
    act_modules: Sequence[Module]

    def close(self) -> None:
        """Release what the world holds (sockets, files); idempotent."""
        ...


SensorFactory = Callable[[StartContext, VehicleModel], Module]

SENSOR_MODULES: list[SensorFactory] = [
    lambda c, m: GroundTruthModule(c.bus, c.params, m, *c.home),
    lambda c, m: BatterySimulatorModule(c.bus, c.params),
    lambda c, m: ImuSimModule(c.bus, c.params, m, c.rng),
    lambda c, m: MagSimModule(c.bus, c.params, m, c.rng, c.home[0], c.home[1]),
    lambda c, m: BaroSimModule(c.bus, c.params, m, c.rng, c.home[2]),
    lambda c, m: GpsSimModule(c.bus, c.params, m, c.rng, *c.home),
    lambda c, m: airspeed_sensor_for(c.bus, c.params, m, c.rng, c.home[2]),
]
"""The built-in world's sense modules, in tick order (ground truth, the battery, then the
sensor models: IMU, magnetometer, barometer, GNSS, airspeed — the last publishes only for a
fixed-wing model, as PX4 SIH, and gives an airplane model the home altitude for its air)."""


class SimulatedWorld:
    """The built-in world: ``model`` stepped by a :class:`hil.dynamics.DynamicsModule`, seen
    through :data:`SENSOR_MODULES`.

    Attributes besides :class:`World`'s: ``dynamics`` (the simulator module), ``groundtruth``
    and ``battery`` (the sense modules of those kinds, None if absent).
    """

    def __init__(self, ctx: StartContext, model: VehicleModel, vehicle_name: str = "") -> None:
        self.model = model
        self.vehicle_type: str = getattr(model, "vehicle_type", "multicopter")
        self.name = f"simulated dynamics ({vehicle_name})" if vehicle_name else "simulated dynamics"
        self.dynamics = DynamicsModule(ctx.bus, ctx.params, model)
        self.sense_modules: list[Module] = [make(ctx, model) for make in SENSOR_MODULES]
        stop_rotor = lambda: "EMU_MOTFAIL_STOP" in ctx.params and bool(ctx.params["EMU_MOTFAIL_STOP"])  # noqa: E731
        self.failure_injector = FailureInjector(ctx.bus, sensor_failure_handlers(self.sense_modules,
                                                                                 self.dynamics, stop_rotor))
        self.sense_modules.insert(0, self.failure_injector)
        self.act_modules: list[Module] = [self.dynamics]
        self.groundtruth = next((m for m in self.sense_modules if isinstance(m, GroundTruthModule)), None)
        self.battery = next((m for m in self.sense_modules if isinstance(m, BatterySimulatorModule)), None)

    def close(self) -> None:
        pass
