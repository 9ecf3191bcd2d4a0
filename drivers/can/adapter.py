"""A dronecan driver over a python-can Bus the application owns.

dronecan 1.0.27's bundled python-can driver is broken with python-can 4.6 (flush_tx_buffer
raises NotImplementedError; recv timeout in ms; KeyError 'bitrate'; dronecan/pydronecan#79).
This adapter lets ``dronecan.node.Node`` run on any python-can interface::

    node = dronecan.node.Node(PyCanDriver(can.Bus("can0", interface="socketcan")), node_id=20)
"""

from __future__ import annotations

import time

import can
from dronecan.driver.common import AbstractDriver, CANFrame


class PyCanDriver(AbstractDriver):
    """dronecan ``AbstractDriver`` on a python-can ``BusABC`` (29-bit frames only).

    Args:
        bus: an open python-can bus.
        own_bus: ``close()`` shuts the bus down.
        own_node_id: drop received frames whose source node is this ID (interfaces that echo
            our own frames, e.g. udp_multicast); None keeps everything.
    """

    def __init__(self, bus: can.BusABC, own_bus: bool = True, own_node_id: int | None = None) -> None:
        super().__init__()
        self.bus = bus
        self.own_bus = own_bus
        self.own_node_id = own_node_id

    def send_frame(self, frame: CANFrame) -> None:
        self.bus.send(can.Message(arbitration_id=frame.id, is_extended_id=frame.extended,
                                  data=bytes(frame.data)))
        frame.ts_monotonic = time.monotonic()
        frame.ts_real = time.time()
        self._tx_hook(frame)

    def send(self, message_id: int, message: bytes, extended: bool = False, canfd: bool = False) -> None:
        self.send_frame(CANFrame(message_id, bytearray(message), extended, canfd=canfd))

    def receive(self, timeout: float | None = None) -> CANFrame | None:
        m = self.bus.recv(timeout if timeout is not None else 0.0)
        if m is None or not m.is_extended_id or m.is_error_frame or m.is_remote_frame:
            return None
        if self.own_node_id is not None and (m.arbitration_id & 0x7F) == self.own_node_id \
                and not (m.arbitration_id & 0x80):
            return None
        f = CANFrame(m.arbitration_id, bytearray(m.data), True, ts_monotonic=time.monotonic(),
                     ts_real=time.time())
        self._rx_hook(f)
        return f

    def close(self) -> None:
        if self.own_bus:
            self.bus.shutdown()
