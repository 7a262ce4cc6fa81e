"""Where a live view serves (``--live``, ``--live-port``, ``--live-host``), checked before a run starts."""

from __future__ import annotations

import errno
import socket
from dataclasses import dataclass

DEFAULT_HOST = "127.0.0.1"  # this machine only; another address must be asked for (--live-host)
DEFAULT_PORT = 8765  # Foxglove's default
LAYOUT = "docs/foxglove/swarm-layout.json"
HINT = f"in Foxglove: Open connection > Foxglove WebSocket; layout {LAYOUT}"


@dataclass(frozen=True)
class LiveAddress:
    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def problem(self) -> str | None:
        """Why a live view cannot serve here (the port in use, not an address of this machine), or None."""
        if not 1 <= self.port <= 65535:
            return f"--live-port {self.port}: a TCP port, 1..65535"
        probe = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            probe.bind((self.host, self.port))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                return f"port {self.port} on {self.host} is in use (another live view?): choose another with --live-port"
            return f"cannot serve a live view on {self.host}:{self.port}: {exc.strerror or exc}"
        finally:
            probe.close()
        return None
