"""What a run holds before anything starts: a ROS domain of its own (a lock file only this user can write) and
its output directory (claimed exclusively), and the notes on them a failed run prints."""

from __future__ import annotations

import fcntl
import os
import stat
from pathlib import Path

DOMAIN_IDS = range(10, 101)  # ROS_DOMAIN_IDs the launcher picks from (0..101 are safe with default ports)


class LaunchRefused(RuntimeError):
    """Nothing was started: bad input or a resource another run holds (exit 2)."""


def lock_directory() -> Path:
    """Where the domain locks live: a directory only this user can write.

    ``$XDG_RUNTIME_DIR/swarm-seek``, else ``$XDG_CACHE_HOME`` (or ``~/.cache``) ``/swarm-seek/locks``;
    never the shared /tmp, where another user could hold or plant the lock files."""
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    directory = Path(runtime) / "swarm-seek" if runtime else cache / "swarm-seek" / "locks"
    try:
        directory.mkdir(parents=True, exist_ok=True, mode=0o700)
        info = os.lstat(directory)
        if not stat.S_ISDIR(info.st_mode) or info.st_uid != os.getuid():
            raise LaunchRefused(f"{directory}: the domain-lock directory is not a directory of yours; remove it")
        if info.st_mode & 0o077:
            os.chmod(directory, 0o700)
    except OSError as exc:
        raise LaunchRefused(f"{directory}: cannot use it for the domain locks: {exc.strerror}") from exc
    return directory


class DomainLock:
    """Holds a ROS_DOMAIN_ID for this run so that concurrent runs never share one."""

    def __init__(self, requested: int | None):
        self.fd: int | None = None
        directory = lock_directory()
        candidates = [requested] if requested is not None else list(DOMAIN_IDS)
        start = os.getpid() % len(candidates)
        for domain in candidates[start:] + candidates[:start]:
            path = directory / f"domain-{domain}.lock"
            try:  # no O_TRUNC, and never through a link
                fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o600)
            except OSError as exc:
                raise LaunchRefused(f"{path}: cannot open the domain lock: {exc.strerror}") from exc
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                continue
            self.fd, self.domain = fd, domain
            return
        raise LaunchRefused(
            f"ROS_DOMAIN_ID {requested} is in use by another swarm-seek run (choose another --domain-id)"
            if requested is not None
            else f"every ROS_DOMAIN_ID in {DOMAIN_IDS.start}..{DOMAIN_IDS.stop - 1} is in use by other swarm-seek runs"
        )

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


def claim_output(out: Path) -> Path:
    """Create DIR and DIR/run.mcap exclusively, before anything starts; returns the bag path.

    A second launch with the same --out (or a DIR holding a bag already) is refused here, so two
    runs never write one bag. The recorder then writes into the claimed file."""
    bag = out / "run.mcap"
    try:
        out.mkdir(parents=True, exist_ok=True)
        os.close(os.open(bag, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644))
        (out / "logs").mkdir(exist_ok=True)
    except FileExistsError as exc:
        if Path(exc.filename or "") == bag:
            raise LaunchRefused(f"{bag} exists already (an earlier run, or one running now): choose another --out") from exc
        raise LaunchRefused(f"--out {out}: {exc.filename} is a file, not a directory") from exc
    except OSError as exc:
        raise LaunchRefused(f"--out {out}: cannot write there ({exc.filename}: {exc.strerror})") from exc
    return bag


def disk_note(out: Path) -> str:
    """A remark when the disk holding ``out`` is full (children's own error lines may not have reached their logs)."""
    try:
        info = os.statvfs(out)
    except OSError:
        return ""
    return f"; the disk holding {out} is full (no space left on device)" if info.f_bavail * info.f_frsize < 2**16 else ""


def bag_note(bag: Path) -> str:
    """What the user can look at after a failed or interrupted run."""
    from swarm_runtime.bag_reader import UNFINISHED, BagError, bag_status

    if bag.is_file() and bag.stat().st_size > 0:
        try:
            unfinished = bag_status(bag) == UNFINISHED
        except BagError:
            return f"{bag} is not a readable bag"
        if unfinished:
            return f"the bag so far is {bag}, unfinished (scripts/repair_bag.sh {bag} finishes it)"
        return f"the bag so far is {bag}"
    bag.unlink(missing_ok=True)  # the empty claim: nothing was recorded
    return "no bag was written"
