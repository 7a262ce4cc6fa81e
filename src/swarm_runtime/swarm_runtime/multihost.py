"""A real-time swarm on several "hosts": ``scripts/multihost.sh [SCENARIO] [--hosts K] [--loss PERCENT] [--out DIR]``.

Each host is a Linux network namespace with one address on a private /24;
the namespaces are joined by veth pairs to a bridge that itself lives in a
namespace of its own, so no traffic touches the machine's interfaces. Host 1
runs the simulator and the recorder, hosts 2..K the agents (round robin).
Discovery is Fast DDS's multicast on that subnet
(ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET), over UDP only (config/fastdds_multihost.xml:
no shared memory between the namespaces). ``--loss`` drops that percentage
of the frames the bridge forwards, at random (nftables ``numgen random``).
The run itself is run_swarm.sh's (--realtime), with the same outputs, and
summary.json gains ``network``: hosts, loss, the measurement-to-command
latency across hosts. Every namespace, link and rule is removed on every
exit path but SIGKILL (then: ``ip netns list``, names ``swarm<pid>-*``).
Needs root, iproute2 and (for --loss) nftables.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys

from swarm_agent import exit_codes
from swarm_runtime import launcher

SUBNET = "10.77.0"  # inside the namespaces only


class NetworkError(RuntimeError):
    """A namespace, link or rule could not be made; the message names the command."""


def _ip(*args: str) -> None:
    proc = subprocess.run(["ip", *args], capture_output=True, text=True)
    if proc.returncode != 0:
        raise NetworkError(f"ip {' '.join(args)}: {proc.stderr.strip()}")


class Network:
    """The namespaces of one multi-host run: a bridge and ``hosts`` hosts; ``remove()`` undoes everything."""

    def __init__(self, hosts: int, loss_percent: float):
        self.prefix = f"swarm{os.getpid()}"
        self.bridge = f"{self.prefix}-br"
        self.hosts = [f"{self.prefix}-h{k}" for k in range(1, hosts + 1)]
        self.loss_percent = loss_percent
        self.made: list[str] = []

    def create(self) -> None:
        _ip("netns", "add", self.bridge)
        self.made.append(self.bridge)
        _ip("-n", self.bridge, "link", "add", "br0", "type", "bridge")
        _ip("-n", self.bridge, "link", "set", "br0", "up")
        for k, host in enumerate(self.hosts, start=1):
            _ip("netns", "add", host)
            self.made.append(host)
            # Both ends are made inside the bridge's namespace; one moves to the host: nothing in the root namespace.
            _ip("-n", self.bridge, "link", "add", f"v{k}", "type", "veth", "peer", "name", "eth0", "netns", host)
            _ip("-n", self.bridge, "link", "set", f"v{k}", "master", "br0")
            _ip("-n", self.bridge, "link", "set", f"v{k}", "up")
            _ip("-n", host, "addr", "add", f"{SUBNET}.{k}/24", "dev", "eth0")
            _ip("-n", host, "link", "set", "eth0", "up")
            _ip("-n", host, "link", "set", "lo", "up")
            _ip("-n", host, "route", "add", "224.0.0.0/4", "dev", "eth0")  # DDS discovery multicast
        if self.loss_percent > 0:
            rules = (
                "table bridge swarm_loss {\n  chain forward {\n    type filter hook forward priority 0; policy accept;\n"
                f"    numgen random mod 10000 < {int(round(self.loss_percent * 100))} drop\n  }}\n}}\n"
            )
            proc = subprocess.run(
                ["ip", "netns", "exec", self.bridge, "nft", "-f", "-"], input=rules, capture_output=True, text=True
            )
            if proc.returncode != 0:
                raise NetworkError(f"nft (packet loss rule): {proc.stderr.strip()}")

    def placement(self, name: str) -> list[str]:
        """The command prefix that runs process ``name`` on its host."""
        if name.startswith("agent"):  # agent_3, or a group agents_5-8 (placed by its first agent)
            agent_hosts = self.hosts[1:] or self.hosts
            host = agent_hosts[(int(name.split("_")[1].split("-")[0]) - 1) % len(agent_hosts)]
        else:
            host = self.hosts[0]
        return ["ip", "netns", "exec", host]

    def remove(self) -> None:
        """Delete every namespace made (their links and rules go with them)."""
        for ns in reversed(self.made):
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
        self.made.clear()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="multihost.sh", description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default="scenarios/default.yaml")
    parser.add_argument("--hosts", type=int, default=3, help="hosts (network namespaces), at least 2 (default 3)")
    parser.add_argument("--loss", type=float, default=0.0, help="percent of the frames between hosts to drop (default 0)")
    parser.add_argument("--out", help="output directory (default runs/<scenario>/<date-time>)")
    opts, rest = parser.parse_known_args(argv)
    problem = None
    if os.geteuid() != 0:
        problem = "multihost.sh makes network namespaces: run it as root"
    elif shutil.which("ip") is None or (opts.loss > 0 and shutil.which("nft") is None):
        problem = "multihost.sh needs iproute2 and, for --loss, nftables (scripts/setup.sh installs them as root)"
    elif opts.hosts < 2:
        problem = f"--hosts {opts.hosts}: at least 2 (the simulator's host and the agents')"
    elif not 0.0 <= opts.loss < 100.0:
        problem = f"--loss {opts.loss:g}: a percentage in 0..100"
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    net = Network(opts.hosts, opts.loss)
    try:
        net.create()
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SUBNET"
        os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(launcher.config_file("fastdds_multihost.xml"))
        print(f"multihost: {opts.hosts} hosts {', '.join(net.hosts)} on {SUBNET}.0/24, {opts.loss:g} % loss", flush=True)
        args = [opts.scenario, "--realtime", *(["--out", opts.out] if opts.out else []), *rest]
        code, out = launcher.launch(args, placement=net.placement)
    except NetworkError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exit_codes.FAILED
    finally:
        net.remove()
    if code == exit_codes.OK and out is not None:
        summary_path, progress = out / "summary.json", json.loads((out / "logs" / "progress.json").read_text())
        summary = json.loads(summary_path.read_text())
        summary["network"] = {
            "hosts": opts.hosts,
            "loss_percent": opts.loss,
            "latency_p50_ms": progress.get("latency_p50_ms"),
            "latency_p99_ms": progress.get("latency_p99_ms"),
            "missed_fraction": progress.get("missed_fraction"),
        }
        summary_path.write_text(json.dumps(summary, indent=2) + "\n")
    return code


if __name__ == "__main__":
    sys.exit(main())
