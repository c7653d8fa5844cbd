"""benchmarks/discovery.py: the RTPS datagrams it reads off the loopback interface, and what it
concludes from them (whose announcement, whose answer, when the newer participant knew the older)."""

import struct
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from discovery import INITIAL_PEERS, PDP_WRITER, decode, handshake, rtps_port_range  # noqa: E402

pytestmark = pytest.mark.core

PREFIX = bytes(range(12))
DOMAIN = 123  # ports 38150-38399


def _submessage(kind: int, body: bytes) -> bytes:
    return struct.pack("<BBH", kind, 0x01, len(body)) + body  # little endian, as Fast DDS sends


def _frame(port: int, *submessages: bytes) -> bytes:
    """An Ethernet frame of one UDP datagram from 127.0.0.1:50000 to 127.0.0.1:`port` with an RTPS message."""
    rtps = b"RTPS" + bytes([2, 3, 1, 15]) + PREFIX + b"".join(submessages)
    udp = struct.pack("!HHHH", 50000, port, 8 + len(rtps), 0) + rtps
    ip = bytes([0x45, 0, 0, 0, 0, 0, 0, 0, 64, 17, 0, 0, 127, 0, 0, 1, 127, 0, 0, 1])
    return bytes(12) + b"\x08\x00" + ip + udp


def _data(writer: int) -> bytes:
    # extraFlags, octetsToInlineQos, readerId, writerId (big endian: entity ids are octets), sequence number
    return _submessage(0x15, struct.pack("<HH", 0, 16) + struct.pack(">II", 0, writer) + bytes(8))


def test_a_participant_announcement_is_told_from_other_traffic():
    info_ts = _submessage(0x09, bytes(8))
    assert decode(_frame(38160, info_ts, _data(PDP_WRITER)), rtps_port_range(DOMAIN)) == (PREFIX.hex(), {"pdp"})
    endpoint_data = _data(0x000003C2)  # a publication's description (EDP), not a participant's
    heartbeat = _submessage(0x07, bytes(28))
    assert decode(_frame(38161, endpoint_data, heartbeat), rtps_port_range(DOMAIN)) == (PREFIX.hex(), {"hb"})


def test_other_domains_and_other_protocols_are_ignored():
    assert decode(_frame(7410, _data(PDP_WRITER)), rtps_port_range(DOMAIN)) is None  # domain 0
    not_rtps = _frame(38160, b"")[:-20] + b"XXXX" + bytes(16)
    assert decode(not_rtps, rtps_port_range(DOMAIN)) is None


def test_an_answer_within_the_burst_then_the_next_periodic_announcement():
    """The capture of a lost answer (BENCHMARKS.md, Session 9): the older participant answers 0.2 ms
    into the newer one's first burst, and the newer one talks to it only 3 s later."""
    older, newer, spawn, first = "a" * 24, "b" * 24, 100.0, 100.5
    packets = [(99.0, older, {"pdp"})]  # the older one's own announcement, before the spawn
    packets += [(first + i * 1e-5, newer, {"pdp"}) for i in range(2)]
    packets += [(first + 2e-4, older, {"pdp"}), (first + 2.1e-4, older, {"hb"})]
    packets += [(first + 2e-5 + i * 1e-5, newer, {"pdp"}) for i in range(INITIAL_PEERS - 2)]
    packets += [(first + 0.1, newer, {"pdp"}), (103.4, older, {"pdp"}), (103.41, newer, {"hb", "acknack"})]
    packets.sort()
    burst, reply, knew = handshake(packets, {older}, spawn)
    assert reply == pytest.approx(0.2) and reply < burst == pytest.approx((INITIAL_PEERS - 1) * 1e-2)
    assert knew == pytest.approx(3.41)
