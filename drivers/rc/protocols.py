"""Protocol mixins: SBUS and CRSF frame -> InputRc mapping, shared by serial and virtual receivers."""

from __future__ import annotations

from drivers.rc.crsf import CrsfChannels, CrsfLinkStatistics, CrsfParser
from drivers.rc.sbus import SbusFrame, SbusParser
from fcu.msg._types import NAN
from fcu.msg.rc import RC_INPUT_SOURCE_PX4FMU_CRSF, RC_INPUT_SOURCE_PX4FMU_SBUS, ZERO_CHANNELS, InputRc

SBUS_FAKE_RSSI = 255
"""PX4 rc_input reports rssi 255 ("not measured") for SBUS without RC_RSSI_PWM_CHAN/analog RSSI."""


class SbusProtocol:
    """SBUS -> input_rc as PX4 ``rc_input``: 18 channels, rssi 255, rc_failsafe from the failsafe
    flag, rc_lost false (all channels valid), rc_lost_frame_count = decoder frame drops."""

    module_name = "rc_input"
    lost_timeout_us: int | None = None

    def _init_protocol(self) -> None:
        self.parser = SbusParser()

    def _feed(self, data: bytes) -> list[SbusFrame]:
        return self.parser.feed(data)

    def _frames_to_input(self, frames: list[SbusFrame], now_us: int) -> InputRc | None:
        f = frames[-1]
        return InputRc(timestamp_us=now_us, channel_count=18, values=f.channels_us, rssi=SBUS_FAKE_RSSI,
                       rc_lost=False, rc_failsafe=f.failsafe,
                       frame_drop_count=self.parser.frame_drops & 0xFFFF,
                       input_source=RC_INPUT_SOURCE_PX4FMU_SBUS, timestamp_last_signal_us=now_us)


class CrsfProtocol:
    """CRSF -> input_rc as PX4 ``crsf_rc``: published every poll; 16 channels; rssi -1;
    rssi_dbm/link_quality from LINK_STATISTICS, invalidated (NaN/-1) 100 ms after the last
    packet; rc_lost = rc_failsafe = no RC_CHANNELS_PACKED for 50 ms."""

    module_name = "crsf_rc"
    lost_timeout_us: int | None = 50_000
    LINK_TIMEOUT_US = 100_000

    def _init_protocol(self) -> None:
        self.parser = CrsfParser()
        self._values: tuple[int, ...] = ZERO_CHANNELS
        self._last_signal_us: int | None = None
        self._last_packet_us: int | None = None
        self._rssi_dbm = NAN
        self._lq = -1

    def _feed(self, data: bytes) -> list:
        return self.parser.feed(data)

    def _frames_to_input(self, frames: list, now_us: int) -> InputRc | None:
        for f in frames:
            self._last_packet_us = now_us
            if isinstance(f, CrsfChannels):
                self._last_signal_us = now_us
                self._values = f.channels_us + (0, 0)
            elif isinstance(f, CrsfLinkStatistics):
                self._rssi_dbm = f.rssi_dbm
                self._lq = f.uplink_link_quality
        return self._publish(now_us)

    def _idle(self, now_us: int) -> InputRc | None:
        return self._publish(now_us)

    def _publish(self, now_us: int) -> InputRc:
        if self._last_packet_us is None or now_us - self._last_packet_us > self.LINK_TIMEOUT_US:
            self._rssi_dbm = NAN
            self._lq = -1
        last = self._last_signal_us
        lost = last is None or now_us - last > self.lost_timeout_us
        lq = self._lq if -1 <= self._lq <= 127 else 127
        return InputRc(timestamp_us=now_us, channel_count=16, values=self._values, rssi=-1,
                       rc_lost=lost, rc_failsafe=lost, frame_drop_count=self.parser.frame_drops & 0xFFFF,
                       link_quality=lq, input_source=RC_INPUT_SOURCE_PX4FMU_CRSF,
                       timestamp_last_signal_us=0 if last is None else last, rssi_dbm=self._rssi_dbm)
