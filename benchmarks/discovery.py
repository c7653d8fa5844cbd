"""When a new ROS process and one already running find each other over Fast DDS on loopback.

Run by hand: `python benchmarks/discovery.py [--rounds 10] [--wait 0.5] [--capture]`. Each round
this process makes a participant (a plain rclpy node, `older`: what a user's subscriber is when
kf_estimator starts), waits `--wait` s, spawns a plain rclpy node in a new interpreter (`newer`)
and prints, from the spawn, when the newer node's participant existed and when each node saw the
other in its graph. Neither node is this package's: the delay, when there is one, is DDS's.

`--capture` (Linux, needs CAP_NET_RAW: reads the loopback interface, sends nothing) also decodes
the RTPS datagrams of the domain's ports and prints, from the newer participant's first
announcement (DATA(p)): the end of that first burst (one datagram to each of the INITIAL_PEERS = 32 ports
rmw_fastrtps's LOCALHOST range gives its initial peers), the older participant's reply (its DATA(p),
sent to the newer one alone when it learns of a new participant) and when the newer one first
sent the older one something else (a HEARTBEAT or ACKNACK: it had the older one's DATA(p) then).
Fast DDS 2.14's `RTPSParticipantImpl::enable()` sends that first burst before it attaches its
receivers to its sockets (`UDPChannelResource` drops what comes before: "Received Message, but no
receiver attached"); a reply that arrives within the burst is lost, and the older participant,
knowing the newer one, does not reply to its later announcements: the newer one learns of it at
the older one's next periodic announcement (every 3 s by default). BENCHMARKS.md, "Session 9:
warm start".

ROS network rule: loopback only, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, ROS_DOMAIN_ID from the
environment (default 90), logs in a temporary folder.
"""

from __future__ import annotations

import argparse
import os
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

NEWER = """
import sys, time
t0 = float(sys.argv[1])
import rclpy
rclpy.init()
node = rclpy.create_node("discovery_newer")
print("participant", time.time() - t0, flush=True)
end = time.time() + 8
while time.time() < end and "discovery_older" not in node.get_node_names():
    time.sleep(0.005)
print("saw", time.time() - t0, flush=True)
time.sleep(0.5)
"""
PDP_WRITER = 0x000100C2  # ENTITYID_SPDP_BUILTIN_RTPSParticipant_WRITER
DATA, HEARTBEAT, ACKNACK = 0x15, 0x07, 0x06
INITIAL_PEERS = 32  # rmw_fastrtps 8.4 (Jazzy), LOCALHOST: 127.0.0.1 at the unicast ports of participants 0-31


def rtps_port_range(domain: int) -> range:
    """The domain's ports (RTPS 9.6.1.1: PB 7400 + DG 250 * domain, multicast and unicast, 120 participants)."""
    base = 7400 + 250 * domain
    return range(base, base + 250)


def decode(frame: bytes, ports: range) -> tuple[str, set[str]] | None:
    """(sender's GUID prefix, kinds of submessage: 'pdp', 'hb', 'acknack') of an RTPS datagram in
    an Ethernet frame to or from one of `ports`; None for anything else."""
    if frame[12:14] != b"\x08\x00" or frame[23] != 17:  # IPv4, UDP
        return None
    udp = 14 + (frame[14] & 15) * 4
    source, dest = struct.unpack("!HH", frame[udp : udp + 4])
    rtps = frame[udp + 8 :]
    if (source not in ports and dest not in ports) or rtps[:4] != b"RTPS":
        return None
    kinds, i = set(), 20
    while i + 4 <= len(rtps):
        kind, flags = rtps[i], rtps[i + 1]
        (length,) = struct.unpack("<H" if flags & 1 else ">H", rtps[i + 2 : i + 4])
        if kind == DATA and struct.unpack(">I", rtps[i + 12 : i + 16])[0] == PDP_WRITER:
            kinds.add("pdp")
        kinds |= {"hb"} if kind == HEARTBEAT else {"acknack"} if kind == ACKNACK else set()
        if length == 0:
            break
        i += 4 + length
    return rtps[8:20].hex(), kinds


class Capture:
    """Loopback RTPS datagrams of the domain, (time, sender prefix, kinds), in a thread."""

    def __init__(self, domain: int) -> None:
        self.packets: list[tuple[float, str, set[str]]] = []
        self._socket = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(3))  # ETH_P_ALL
        self._socket.bind(("lo", 0))
        self._ports = rtps_port_range(domain)
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        while True:
            frame, address = self._socket.recvfrom(65535)
            if address[2] == socket.PACKET_OUTGOING:  # loopback shows each datagram twice
                continue
            decoded = decode(frame, self._ports)
            if decoded:
                self.packets.append((time.time(), *decoded))


def handshake(packets: list[tuple[float, str, set[str]]], older: set[str], since: float) -> list[float]:
    """[burst end, reply] in ms from the newer participant's first DATA(p) after `since`, and its
    first HEARTBEAT/ACKNACK in s from `since` (nan where not seen); `older`: the prefixes seen before."""
    after = [p for p in packets if p[0] >= since]
    first = next((p for p in after if p[1] not in older and "pdp" in p[2]), None)
    if first is None:
        return [float("nan")] * 3
    t0, newer = first[0], first[1]
    burst = [t for t, prefix, kinds in after if prefix == newer and "pdp" in kinds][:INITIAL_PEERS]
    reply = next((t for t, prefix, kinds in after if prefix in older and "pdp" in kinds and t >= t0), float("nan"))
    talk = next((t for t, prefix, kinds in after if prefix == newer and kinds & {"hb", "acknack"}), float("nan"))
    return [(burst[-1] - t0) * 1e3, (reply - t0) * 1e3, talk - since]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=10)
    parser.add_argument("--wait", type=float, default=0.5, help="s between the older participant and the spawn")
    parser.add_argument("--capture", action="store_true", help="decode loopback RTPS (module docstring)")
    args = parser.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", "90")
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_LOG_DIR=tempfile.mkdtemp(prefix="discovery_"))
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    import rclpy

    capture = Capture(int(os.environ["ROS_DOMAIN_ID"])) if args.capture else None
    print(f"ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']}, LOCALHOST; s from the spawn of the newer node")
    header = f"{'round':>5s}{'participant':>12s}{'older saw':>10s}{'newer saw':>10s}"
    if capture:
        header += f"{'burst ms':>10s}{'reply ms':>10s}{'newer knew s':>13s}  reply"
    print(header)
    for round_ in range(args.rounds):
        context = rclpy.Context()
        rclpy.init(context=context)
        older = rclpy.create_node("discovery_older", context=context)
        time.sleep(args.wait)
        known = {p[1] for p in capture.packets} if capture else set()
        spawn = time.time()
        newer = subprocess.Popen([sys.executable, "-c", NEWER, str(spawn)], stdout=subprocess.PIPE, text=True)
        saw = float("nan")
        while time.time() - spawn < 8 and newer.poll() is None:
            if "discovery_newer" in older.get_node_names():
                saw = time.time() - spawn
                break
            time.sleep(0.005)
        report = dict(line.split() for line in newer.communicate(timeout=20)[0].splitlines())
        line = f"{round_:5d}{float(report['participant']):12.3f}{saw:10.3f}{float(report['saw']):10.3f}"
        if capture:
            burst, reply, knew = handshake(capture.packets, known, spawn)
            line += f"{burst:10.2f}{reply:10.2f}{knew:13.3f}  {'within the burst' if reply < burst else 'after'}"
        print(line, flush=True)
        older.destroy_node()
        rclpy.shutdown(context=context)


if __name__ == "__main__":
    main()
