"""The PX4 MAVLink endpoint (PX4 ``src/modules/mavlink``): receiver, streams, commands, params.

Public API: :class:`MavlinkEndpoint`, :class:`MavlinkLink`, :class:`MavlinkReceiver`,
:class:`MavlinkStreamer`, :func:`open_link`, :func:`sitl_links`, :class:`EndpointConfig`.
Streams are packed without pymavlink message objects (:mod:`fcu.mavlink.wire`, byte-identical
to pymavlink); each link queues its frames and writes them once per update; stream rates are
scaled to the link's data rate as PX4 does; ``telemetry_status`` reports each link's remote.
"""

from fcu.mavlink.endpoint import EndpointConfig, LinkConfig, MavlinkEndpoint, open_link, sitl_links
from fcu.mavlink.link import MavlinkLink
from fcu.mavlink.receiver import MavlinkReceiver
from fcu.mavlink.streamer import MavlinkStreamer

__all__ = ["EndpointConfig", "LinkConfig", "MavlinkEndpoint", "MavlinkLink", "MavlinkReceiver",
           "MavlinkStreamer", "open_link", "sitl_links"]
