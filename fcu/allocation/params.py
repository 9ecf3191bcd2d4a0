"""Control allocator parameters (PX4 ``src/modules/control_allocator/module.yaml``).

Rotor geometry defaults are the emulator's default airframe, Generic Quad X (SYS_AUTOSTART
4001), not PX4's yaml defaults (CA_ROTOR_COUNT 0, positions 0). The simulated airframe
(hil/dynamics) reads the same parameters by name.
"""

from fcu.params import ParamDef, param_float, param_int

MAX_ROTORS = 8
MAX_CONTROL_SURFACES = 8

CONTROL_SURFACE_TYPES = (
    (0, "(Not set)"), (1, "Left Aileron"), (2, "Right Aileron"), (3, "Elevator"), (4, "Rudder"),
    (5, "Left Elevon"), (6, "Right Elevon"), (7, "Left V-Tail"), (8, "Right V-Tail"), (9, "Left Flap"),
    (10, "Right Flap"), (11, "Airbrake"), (12, "Custom"), (13, "Left A-tail"), (14, "Right A-tail"),
    (15, "Single Channel Aileron"), (16, "Steering Wheel"), (17, "Left Spoiler"), (18, "Right Spoiler"))
"""CA_SV_CSn_TYPE values (PX4 control_allocator module.yaml)."""

_AIRFRAMES = ((0, "Multirotor"), (1, "Fixed-wing"), (2, "Standard VTOL"), (3, "Tiltrotor VTOL"),
              (4, "Tailsitter VTOL"), (5, "Rover (Ackermann)"), (6, "Rover (Differential)"),
              (7, "Motors (6DOF)"), (8, "Multirotor with Tilt"), (9, "Custom"),
              (10, "Helicopter (tail ESC)"), (11, "Helicopter (tail Servo)"), (12, "Helicopter (Coaxial)"),
              (13, "Rover (Mecanum)"))

# Generic Quad X (4001): (px, py, km) of Motor1..4; 1 front-right CCW, 2 rear-left CCW,
# 3 front-left CW, 4 rear-right CW.
QUAD_X: tuple[tuple[float, float, float], ...] = (
    (0.15, 0.15, 0.05), (-0.15, -0.15, 0.05), (0.15, -0.15, -0.05), (-0.15, 0.15, -0.05))


def _rotor_params(i: int) -> tuple[ParamDef, ...]:
    px, py, km = QUAD_X[i] if i < len(QUAD_X) else (0.0, 0.0, 0.05)
    n = f"CA_ROTOR{i}_"
    return (
        param_float(n + "PX", px, -100.0, 100.0, "m", f"Position of rotor {i} along X body axis"),
        param_float(n + "PY", py, -100.0, 100.0, "m", f"Position of rotor {i} along Y body axis"),
        param_float(n + "PZ", 0.0, -100.0, 100.0, "m", f"Position of rotor {i} along Z body axis"),
        param_float(n + "AX", 0.0, -100.0, 100.0, "", f"Axis of rotor {i} thrust vector, X body axis"),
        param_float(n + "AY", 0.0, -100.0, 100.0, "", f"Axis of rotor {i} thrust vector, Y body axis"),
        param_float(n + "AZ", -1.0, -100.0, 100.0, "", f"Axis of rotor {i} thrust vector, Z body axis"),
        param_float(n + "CT", 6.5, 0.0, 100.0, "", f"Thrust coefficient of rotor {i}"),
        param_float(n + "KM", km, -1.0, 1.0, "", f"Moment coefficient of rotor {i} (+CCW, -CW)"),
    )


def _control_surface_params(i: int) -> tuple[ParamDef, ...]:
    n = f"CA_SV_CS{i}_"
    return (
        param_int(n + "TYPE", 0, 0, 18, description=f"Control Surface {i} type",
                  values=CONTROL_SURFACE_TYPES),
        param_float(n + "TRQ_R", 0.0, -1.0, 1.0, "", f"Control Surface {i} roll torque scaling"),
        param_float(n + "TRQ_P", 0.0, -1.0, 1.0, "", f"Control Surface {i} pitch torque scaling"),
        param_float(n + "TRQ_Y", 0.0, -1.0, 1.0, "", f"Control Surface {i} yaw torque scaling"),
        param_float(n + "TRIM", 0.0, -1.0, 1.0, "", f"Control Surface {i} trim"),
        param_float(n + "FLAP", 0.0, -1.0, 1.0, "", f"Control Surface {i} configuration as flap"),
        param_float(n + "SPOIL", 0.0, -1.0, 1.0, "", f"Control Surface {i} configuration as spoiler"),
    )


PARAMS = (
    param_int("CA_AIRFRAME", 0, 0, 13, description="Airframe selection", values=_AIRFRAMES),
    param_int("CA_METHOD", 2, 0, 2, description="Control allocation method",
              values=((0, "Pseudo-inverse with output clipping"),
                      (1, "Pseudo-inverse with sequential desaturation technique"), (2, "Automatic"))),
    param_int("CA_ROTOR_COUNT", 4, 0, MAX_ROTORS, description="Total number of rotors (airframe default 4)",
              values=tuple((n, f"{n} Motor{'s' if n != 1 else ''}") for n in range(MAX_ROTORS + 1))),
    *(d for i in range(MAX_ROTORS) for d in _rotor_params(i)),
    param_int("CA_R_REV", 0, 0, (1 << MAX_ROTORS) - 1,
              description="Bidirectional/Reversible motors (bitmask)"),
    param_int("CA_SV_CS_COUNT", 0, 0, MAX_CONTROL_SURFACES, description="Total number of Control Surfaces",
              values=tuple((n, str(n)) for n in range(MAX_CONTROL_SURFACES + 1))),
    *(d for i in range(MAX_CONTROL_SURFACES) for d in _control_surface_params(i)),
    param_int("CA_FAILURE_MODE", 0, 0, 1, description="Motor failure handling mode",
              values=((0, "Ignore"), (1, "Remove first failed motor from effectiveness"))),
)
