"""Parameters of the MAVLink module (PX4 ``src/modules/mavlink/mavlink_params.yaml``)."""

from fcu.params import param_bool, param_int

PARAMS = (
    param_int("MAV_SYS_ID", 1, 1, 250, description="MAVLink system ID", reboot_required=True),
    param_int("MAV_COMP_ID", 1, 1, 250, description="MAVLink component ID", reboot_required=True),
    param_int("MAV_TYPE", 2, 0, 23,
              description="MAVLink airframe type (PX4 default 0; the quad airframe sets 2)",
              values=((0, "Generic"), (1, "Fixed wing"), (2, "Quadrotor"), (3, "Coaxial"),
                      (4, "Helicopter"), (10, "Ground rover"), (11, "Boat"), (12, "Submarine"),
                      (13, "Hexarotor"), (14, "Octorotor"), (15, "Tricopter"),
                      (19, "VTOL tailsitter duo"), (20, "VTOL tailsitter quad"),
                      (21, "VTOL tiltrotor"), (22, "VTOL standard"), (23, "VTOL tailsitter"))),
    param_int("MAV_PROTO_VER", 2, 1, 2, description="MAVLink protocol version",
              values=((1, "v1, upgrade to v2 on request"), (2, "Always v2"))),
    param_bool("MAV_FWDEXTSP", True, "Forward external setpoint messages"),
    param_bool("MAV_HASH_CHK_EN", True, "Parameter hash check (_HASH_CHECK in PARAM_REQUEST_LIST)"),
    param_int("MAV_SIGN_CFG", 0, 0, 2, description="MAVLink protocol signing",
              values=((0, "Message signing disabled"), (1, "Signing enabled except on USB"),
                      (2, "Signing always enabled"))),
)
