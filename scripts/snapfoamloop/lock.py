# SPDX-License-Identifier: GPL-3.0-or-later
"""One study per case at a time: an flock on a file in the case (released by
the kernel when the holder dies, however it dies) with the holder's pid in
the file, so that a refusal names the running study and a lock left by a
killed one is reported as stale and taken over. Shared by the velocity loop
(CASE/postProcessing/loop.lock) and the continuation study
(CASE/postProcessing/continuation.lock)."""
import fcntl
import os


class LockBusy(RuntimeError):
    """Another process holds the lock; the message names its pid and the file."""


class Lock:
    def __init__(self, path, what="velocity loop"):
        self.path = path
        self.what = what     # named in the refusal: "another <what> (pid N) is running"
        self.fd = None

    def acquire(self):
        """Take the lock; LockBusy when another process holds it, OSError
        when the file cannot be made. Returns a note about a stale lock taken
        over (or None)."""
        os.makedirs(os.path.dirname(self.path), exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 100).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise LockBusy(f"another {self.what} (pid {holder}) is running in this case "
                           f"(lock {self.path}); wait for it to end or stop it first") from None
        stale = os.read(fd, 100).decode(errors="replace").strip()
        note = None
        if stale:
            try:
                os.kill(int(stale), 0)
                alive = True
            except (ValueError, ProcessLookupError):
                alive = False
            except PermissionError:
                alive = True
            note = (f"stale lock of pid {stale} ({'a process of that pid runs, but it does not hold the lock' if alive else 'not running'}); "
                    "taken over")
        os.ftruncate(fd, 0)
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, f"{os.getpid()}\n".encode())
        os.fsync(fd)
        self.fd = fd
        return note

    def release(self):
        if self.fd is not None:
            os.ftruncate(self.fd, 0)
            os.close(self.fd)
            self.fd = None
