"""Where a live view serves (``--live``, ``--live-port``, ``--live-host``), checked before a run starts."""

from __future__ import annotations

import argparse
import errno
import socket
import sys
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

    @property
    def announcement(self) -> str:
        """The line that tells the user where to connect."""
        return f"live view: {self.url} ({HINT})"

    def view_command(self, source: str, realtime: bool) -> list[str]:
        """The live view's command line for a run's scenario file or a replayed bag (swarm_runtime.live_view)."""
        argv = [sys.executable, "-m", "swarm_runtime.live_view", source, "--host", self.host, "--port", str(self.port)]
        return argv + (["--realtime"] if realtime else [])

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


def add_arguments(parser: argparse.ArgumentParser, what: str) -> None:
    """--live, --live-port, --live-host (run_swarm.sh and replay.sh); ``what`` is served: 'the run', 'the replay'."""
    parser.add_argument("--live", action="store_true", help=f"serve {what} to Foxglove while it goes (docs/foxglove.md)")
    parser.add_argument(
        "--live-port", type=int, default=DEFAULT_PORT, metavar="PORT", help="the live view's port (default %(default)s)"
    )
    parser.add_argument(
        "--live-host",
        default=DEFAULT_HOST,
        metavar="ADDRESS",
        help="the address the live view serves on (default %(default)s, this machine only; 0.0.0.0 serves every network)",
    )


def from_arguments(opts: argparse.Namespace) -> LiveAddress | None:
    """The address asked for with --live (None without it)."""
    return LiveAddress(opts.live_host, opts.live_port) if opts.live else None
