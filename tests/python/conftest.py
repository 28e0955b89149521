"""pytest setup shared by the Python tests."""
import os

# Headless rendering (the demo's snapshots); must be set before mujoco is imported.
os.environ.setdefault("MUJOCO_GL", "egl")

import socket


def free_udp_port_blocks(start: int, width: int = 10, size: int = 4):
    """Base ports from `start` in steps of `width` whose first `size` UDP ports on 127.0.0.1 are free now (an
    rt config uses port … port + 3; a fixed port can be held by another process's ephemeral socket)."""
    base = start
    while True:
        socks = []
        try:
            for p in range(base, base + size):
                s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                socks.append(s)
                s.bind(("127.0.0.1", p))
        except OSError:
            base += width
            continue
        finally:
            for s in socks:
                s.close()
        yield base
        base += width
