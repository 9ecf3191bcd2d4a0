"""uXRCE-DDS client parameters (PX4 ``src/modules/uxrce_dds_client/module.yaml``, v1.15).

Only those that mean something without a serial/UDP agent link: the DDS domain and whether
timestamps are translated through the timesync offset. The namespace is not a parameter in
v1.15 (``uxrce_dds_client start -n NS``; SITL passes ``PX4_UXRCE_DDS_NS`` or ``px4_<instance>``).
"""

from fcu.params import param_bool, param_int

PARAMS = (
    param_int("UXRCE_DDS_DOM_ID", 0, 0, 232, "", "uXRCE-DDS domain ID"),
    param_bool("UXRCE_DDS_SYNCT", True, "Enable uXRCE-DDS timestamp synchronization"),
)
