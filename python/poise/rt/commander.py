"""Walking commands for poise_rt over UDP (the datagram of poise/rt/walk_command_channel.hpp).

    from poise.rt import Commander
    with Commander(port=47003) as c:        # commands.port of the rt.yaml
        c.walk(0.3)                          # forward 0.3 m/s: sent now and repeated at `rate` Hz
        ...
        c.stand()                            # stop walking into balancing

    poise rt command --port 47003 --vx 0.3 --for 10      # walk 10 s, then stand

poise_rt acts on the newest accepted datagram and stops a walk whose last one is
older than its commands.timeout (0.5 s by default), so a Commander keeps sending
the current command (a background thread) until stand() or close(). The
velocity saturation and rate limit are poise_rt's (the walking-command rule);
a command beyond reach walks at the nearest reachable one.
"""
from __future__ import annotations

import math
import socket
import struct
import threading
import time
import zlib

MAGIC = b"PWCM"
VERSION = 1
FLAG_WALK = 1
DATAGRAM_BYTES = 32


def encode(sequence: int, walk: bool, vx: float = 0.0, vy: float = 0.0, wz: float = 0.0,
           *, version: int = VERSION) -> bytes:
    """One 32-byte command datagram (little-endian; the CRC-32 of bytes 0–27 last)."""
    if not 0 <= sequence <= 0xFFFFFFFF:
        raise ValueError(f"sequence = {sequence}: expected a uint32")
    body = MAGIC + struct.pack("<HHII3f", version, FLAG_WALK if walk else 0, sequence, 0, vx, vy, wz)
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


class Commander:
    """Sends walking commands to poise_rt's command channel at `rate` Hz (from a thread) until close().

    host, port: the channel (commands.address / commands.port). The first datagram goes out with the first
    walk() / stand(); nothing is sent before."""

    def __init__(self, port: int, host: str = "127.0.0.1", rate: float = 20.0):
        if not 1 <= int(port) <= 65535:
            raise ValueError(f"port = {port}: expected 1..65535 (commands.port of the poise_rt configuration)")
        if not 1.0 <= rate <= 1000.0:
            raise ValueError(f"rate = {rate}: expected 1..1000 Hz (above 2 / commands.timeout)")
        self.address = (host, int(port))
        self.period = 1.0 / rate
        self.sequence = 0
        self.sent = 0
        self._command = None  # (walk, vx, vy, wz)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def walk(self, vx: float = 0.0, vy: float = 0.0, wz: float = 0.0) -> None:
        """Walk at forward vx, lateral vy [m/s] (heading frame, left > 0) and yaw rate wz [rad/s]."""
        for name, v in (("vx", vx), ("vy", vy), ("wz", wz)):
            if not math.isfinite(v):
                raise ValueError(f"{name} = {v}: expected a finite number")
        self._set((True, float(vx), float(vy), float(wz)))

    def stand(self) -> None:
        """Stop walking (the ramp to rest, then the gait's stop) and balance."""
        self._set((False, 0.0, 0.0, 0.0))

    def pause(self) -> None:
        """Stop sending (poise_rt sees the command age: a walk stops after commands.timeout)."""
        with self._lock:
            self._command = None

    def send_raw(self, data: bytes) -> None:
        """Sends `data` as one datagram (tests of the channel's checks)."""
        self._sock.sendto(data, self.address)

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _set(self, command) -> None:
        with self._lock:
            self._command = command
            self._send_locked()

    def _send_locked(self) -> None:
        if self._command is None:
            return
        self.sequence += 1
        self._sock.sendto(encode(self.sequence, *self._command), self.address)
        self.sent += 1

    def _run(self) -> None:
        next_t = time.monotonic()
        while not self._stop.is_set():
            next_t += self.period
            self._stop.wait(max(0.0, next_t - time.monotonic()))
            with self._lock:
                self._send_locked()


def main_from_args(args) -> int:
    """`poise rt command`: walk (or stand) for --for seconds, then stand and exit."""
    import sys

    with Commander(args.port, args.host, args.rate) as c:
        if args.stand:
            c.stand()
        else:
            c.walk(args.vx, args.vy, args.wz)
        print(f"poise rt command: {'stand' if args.stand else f'walk vx={args.vx} vy={args.vy} wz={args.wz}'} "
              f"to {args.host}:{args.port} at {args.rate:g} Hz for {args.duration:g} s", file=sys.stderr)
        try:
            time.sleep(args.duration)
        except KeyboardInterrupt:
            pass
        if not args.stand and not args.keep_walking:
            c.stand()
            time.sleep(3 * c.period)  # a few stand datagrams: the walk stops at once, not after the timeout
    return 0


def add_arguments(p) -> None:
    p.add_argument("--port", type=int, required=True, help="commands.port of the poise_rt configuration")
    p.add_argument("--host", default="127.0.0.1", help="commands.address (default 127.0.0.1)")
    p.add_argument("--vx", type=float, default=0.0, help="forward velocity [m/s]")
    p.add_argument("--vy", type=float, default=0.0, help="lateral velocity [m/s], left > 0")
    p.add_argument("--wz", type=float, default=0.0, help="yaw rate [rad/s], left > 0")
    p.add_argument("--stand", action="store_true", help="send stand (stop walking) instead")
    p.add_argument("--for", dest="duration", type=float, default=10.0, help="seconds to keep sending (default 10)")
    p.add_argument("--rate", type=float, default=20.0, help="datagrams per second (default 20)")
    p.add_argument("--keep-walking", action="store_true",
                   help="at the end just stop sending (poise_rt stops the walk after commands.timeout)")
