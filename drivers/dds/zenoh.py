"""Zenoh transport of the ROS 2 interface, with the keys and attachment of PX4's zenoh module
(rmw_zenoh's layout), for ROS 2 nodes on ``rmw_zenoh_cpp``.

* **Key expression** of a topic: ``<domain>/[<ns>/]fmu/{in,out}/<name>/<DDS type>/<type hash>``,
  e.g. ``0/fmu/in/trajectory_setpoint/px4_msgs::msg::dds_::TrajectorySetpoint_/RIHS01_9a7d…``.
  The hash is the RIHS01 of the pinned release's ``.msg`` (:data:`fcu.dds.px4_msgs.MSGS`).
  Inbound, any hash is accepted (``TypeHashNotSupported`` from Humble-era senders too); a
  sample whose type part names another type is counted in ``stats.wrong_type_writers`` and
  dropped.
* **Payload**: the XCDR1 sample (header ``00 01 00 00`` + body), byte-identical to DDS.
* **Attachment** on what we publish: int64 sequence number, int64 source timestamp (ns), then
  the 16-byte publisher GID with its length byte (33 bytes, PX4's packed ``RmwAttachment``).

Liveliness tokens (``@ros2_lv/...``, needed only for ``ros2 topic list``) are not declared.
The session is a peer listening on ``tcp/127.0.0.1:7447`` by default (what ``rmw_zenohd``
would listen on) with multicast scouting off, so nothing leaves this machine unless the user
gives another endpoint. Zenoh's callback thread queues samples; the scheduler's thread
empties the queue with :meth:`take`.
"""

from __future__ import annotations

import json
import logging
import os
import struct
import time
from collections import deque

import zenoh

from drivers.dds.base import QUEUE_MAX, TransportStats
from fcu.dds.px4_msgs import MSGS
from fcu.dds.topics import IN_BY_NAME, IN_TOPICS, OUT_TOPICS, DdsTopic

log = logging.getLogger("drivers.dds")

_ATTACHMENT = struct.Struct("<qqB16s")


def topic_key(domain: int, namespace: str, topic: DdsTopic) -> str:
    """The rmw_zenoh key expression of ``topic``."""
    ns = namespace.strip("/")
    msg = MSGS[topic.px4_type]
    middle = f"{ns}/{topic.ros_name}" if ns else topic.ros_name
    return f"{domain}/{middle}/{msg.dds_type_name}/{msg.rihs01 or 'TypeHashNotSupported'}"


def attachment(seq: int, source_ns: int, gid: bytes) -> bytes:
    """PX4's 33-byte RmwAttachment."""
    return _ATTACHMENT.pack(seq, source_ns, 16, gid[:16].ljust(16, b"\0"))


class ZenohTransport:
    """A Zenoh session serving /fmu/in (subscriber) and /fmu/out (one publisher per topic).

    Args:
        domain: the ROS domain id, first key chunk (PX4 ZENOH_DOMAIN_ID).
        namespace: topic namespace ("" = none).
        listen, connect: Zenoh endpoints (e.g. ``tcp/127.0.0.1:7447``).
        in_topics, out_topics: the served topics.
    """

    def __init__(self, domain: int = 0, namespace: str = "", listen: list[str] | None = None,
                 connect: list[str] | None = None, in_topics: tuple[DdsTopic, ...] = IN_TOPICS,
                 out_topics: tuple[DdsTopic, ...] = OUT_TOPICS) -> None:
        self.domain = domain
        self.namespace = namespace.strip("/")
        self.stats = TransportStats()
        self._queue: deque[tuple[str, bytes]] = deque()
        self._closed = False
        listen = list(listen or [])
        connect = list(connect or [])
        conf = zenoh.Config()
        conf.insert_json5("mode", json.dumps("peer"))
        conf.insert_json5("listen/endpoints", json.dumps(listen))
        conf.insert_json5("connect/endpoints", json.dumps(connect))
        conf.insert_json5("scouting/multicast/enabled", "false")
        self.session = zenoh.open(conf)
        self._gid = os.urandom(16)
        self._seq = 0
        self._served = {t.name for t in in_topics}
        prefix = f"{domain}/{self.namespace}/fmu/in" if self.namespace else f"{domain}/fmu/in"
        self._prefix = prefix + "/"
        self._sub = self.session.declare_subscriber(prefix + "/**", self._on_sample)
        self._pubs = {t.name: self.session.declare_publisher(topic_key(domain, self.namespace, t),
                                                             congestion_control=zenoh.CongestionControl.DROP)
                      for t in out_topics}
        ends = [*(f"listen {e}" for e in listen), *(f"connect {e}" for e in connect)]
        where = ", ".join(ends) or "no endpoint"
        self.description = f"Zenoh peer ({where}), keys {prefix.rsplit('/', 1)[0]}/{{in,out}}/*"

    def _on_sample(self, sample) -> None:
        try:
            key = str(sample.key_expr)
            if not key.startswith(self._prefix):
                return
            parts = key[len(self._prefix):].split("/")
            name = parts[0]
            topic = IN_BY_NAME.get(name)
            if topic is None or name not in self._served:
                return
            if len(parts) < 2 or parts[1] != topic.dds_type_name:
                self.stats.wrong_type_writers += 1
                return
            self.stats.received += 1
            q = self._queue
            q.append((name, sample.payload.to_bytes()))
            if len(q) > QUEUE_MAX:
                q.popleft()
                self.stats.dropped += 1
        except Exception:  # noqa: BLE001 - never let a bad sample kill Zenoh's callback thread
            log.exception("zenoh sample")

    # --- DdsTransport -------------------------------------------------------------------------

    def take(self) -> list[tuple[str, bytes]]:
        q = self._queue
        if not q:
            return []
        popleft = q.popleft
        return [popleft() for _ in range(len(q))]

    def write(self, name: str, data: bytes) -> None:
        pub = self._pubs.get(name)
        if pub is None:
            return
        self._seq += 1
        pub.put(data, attachment=attachment(self._seq, time.time_ns(), self._gid))
        self.stats.written += 1

    @staticmethod
    def epoch_us() -> int:
        return time.time_ns() // 1000

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            self.session.close()
        except Exception:  # noqa: BLE001 - closing must not raise
            log.debug("closing the zenoh session", exc_info=True)
