"""The PX4 MAVLink endpoint (PX4 ``src/modules/mavlink``): receiver, streams, commands, params.

Public API: :class:`MavlinkEndpoint`, :class:`MavlinkLink`, :class:`MavlinkReceiver`,
:class:`MavlinkStreamer`, :func:`open_link`, :func:`sitl_links`, :class:`EndpointConfig`.
"""

from fcu.mavlink.endpoint import EndpointConfig, LinkConfig, MavlinkEndpoint, open_link, sitl_links
from fcu.mavlink.link import MavlinkLink
from fcu.mavlink.receiver import MavlinkReceiver
from fcu.mavlink.streamer import MavlinkStreamer

__all__ = ["EndpointConfig", "LinkConfig", "MavlinkEndpoint", "MavlinkLink", "MavlinkReceiver",
           "MavlinkStreamer", "open_link", "sitl_links"]
