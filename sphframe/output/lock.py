"""Exclusive ownership of a run's output file.

A run holds an exclusive ``fcntl.flock`` on the sidecar file ``OUT.nc.lock`` for its whole life.
The sidecar also records who holds it (host, PID, start time, command), so that a second writer
(another run, or a ``--restart`` of a run still going) is refused with a message naming the
holder.  The kernel drops a ``flock`` when its process dies (even by SIGKILL), so a sidecar left
by a killed run is *stale*: the next run acquires the lock at once, reports the stale holder and
takes the sidecar over.  The sidecar is removed when the run ends.
"""
from __future__ import annotations

import datetime as _dt
import fcntl
import json
import os
import platform
import sys

from ..errors import ScenarioError


def lock_path(path: str) -> str:
    return str(path) + ".lock"


def _read_holder(fd_or_path) -> dict:
    try:
        if isinstance(fd_or_path, int):
            os.lseek(fd_or_path, 0, os.SEEK_SET)
            raw = os.read(fd_or_path, 4096)
        else:
            with open(fd_or_path, "rb") as fh:
                raw = fh.read(4096)
        return json.loads(raw.decode("utf-8", "replace") or "{}")
    except (OSError, ValueError):
        return {}


def describe_holder(h: dict) -> str:
    return f"host {h.get('host', '?')}, pid {h.get('pid', '?')}, since {h.get('since', '?')}"


def _pid_alive(pid) -> bool:
    try:
        os.kill(int(pid), 0)
    except (OSError, ValueError, TypeError):
        return False
    return True


class OutputLock:
    """``with OutputLock(path, where="--output"):`` or ``acquire()`` / ``release()``."""

    def __init__(self, path: str, where: str = "--output"):
        self.path = str(path)
        self.lock = lock_path(self.path)
        self.where = where
        self.fd = None
        #: the holder recorded in a stale sidecar taken over (None if there was none)
        self.stale = None

    def acquire(self) -> "OutputLock":
        d = os.path.dirname(os.path.abspath(self.path))
        if not os.path.isdir(d):
            raise ScenarioError(f"the output folder '{d}' does not exist (output.path, or -o)", path=self.where)
        for _ in range(20):
            try:
                fd = os.open(self.lock, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o644)
            except OSError as exc:
                raise ScenarioError(f"cannot create the lock file '{self.lock}' next to the output "
                                    f"({exc.strerror or exc}); is the folder writable?", path=self.where) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = _read_holder(fd)
                os.close(fd)
                raise ScenarioError(
                    f"the output file '{self.path}' is being written by another run ({describe_holder(holder)}); "
                    f"two writers would corrupt it. Wait for that run to end, stop it, or choose another output "
                    f"path", path=self.where) from None
            # the sidecar may have been removed (and replaced) by its previous holder between our open and
            # our flock: then we hold a lock on an unlinked file and must try again
            try:
                same = os.fstat(fd).st_ino == os.stat(self.lock).st_ino
            except OSError:
                same = False
            if not same:
                os.close(fd)
                continue
            old = _read_holder(fd)
            if old:
                self.stale = old
                self.stale["alive"] = old.get("host") == platform.node() and _pid_alive(old.get("pid"))
            self.fd = fd
            me = {"host": platform.node(), "pid": os.getpid(),
                  "since": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                  "command": " ".join(sys.argv)[:1000]}
            os.ftruncate(fd, 0)
            os.lseek(fd, 0, os.SEEK_SET)
            os.write(fd, json.dumps(me).encode())
            os.fsync(fd)
            self.holder = me
            return self
        raise ScenarioError(f"could not take the lock '{self.lock}' (it keeps being replaced)", path=self.where)

    def release(self) -> None:
        if self.fd is None:
            return
        try:
            os.unlink(self.lock)  # while still holding it: a waiting opener re-checks the inode
        except OSError:
            pass
        try:
            os.close(self.fd)
        finally:
            self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()


def holder_if_locked(path: str) -> dict | None:
    """The holder of ``path``'s lock if a live process holds it, else None (checks without keeping it)."""
    lp = lock_path(path)
    if not os.path.exists(lp):
        return None
    try:
        fd = os.open(lp, os.O_RDONLY | getattr(os, "O_CLOEXEC", 0))
    except OSError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            return _read_holder(fd) or {"host": "?", "pid": "?"}
        fcntl.flock(fd, fcntl.LOCK_UN)
        return None
    finally:
        os.close(fd)
