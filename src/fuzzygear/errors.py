"""Errors that name what went wrong in terms a user can act on."""

import errno
import os


class InputError(ValueError):
    """Invalid user input. ``str()`` is one line: ``field: what is allowed``.

    Parameters
    ----------
    field : str
        Dotted config path of the offending value (``geometry.pinion.teeth``).
    message : str
        What is wrong and what is allowed.
    """

    def __init__(self, field: str, message: str):
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}")

    def __reduce__(self):
        # rebuilt from both parts when it crosses a process (a pool's worker raised it)
        return type(self), (self.field, self.message)


class Interrupted(Exception):
    """A command stopped by a signal (Ctrl-C, SIGTERM) after committing what had finished.
    ``str()`` is the one line to print: how much is saved and how to resume; ``code`` the exit
    code, 128 + the signal's number (130 for SIGINT, 143 for SIGTERM)."""

    def __init__(self, message: str, code: int = 130):
        self.code = code
        super().__init__(message)


class ConvergenceError(RuntimeError):
    """A quasi-static position whose Newton iteration did not converge."""


class StorageError(Exception):
    """A file that could not be written or read for want of space, a failing disk or a
    permission: neither bad input nor a damaged file nor a failed computation. ``str()`` is
    one line (what failed, what is saved, what to do); ``code`` the exit code: 75
    (EX_TEMPFAIL: free space or fix the disk, then the same command goes on) or 2 (denied:
    the user must choose another folder or make it writable)."""

    def __init__(self, message: str, code: int):
        self.code = code
        super().__init__(message)


# what each kind of failure is, and the advice that goes with it
FULL, FAULT, DENIED = "the disk is full", "disk I/O error", "permission denied"
_ERRNO = {errno.ENOSPC: FULL, errno.EDQUOT: FULL, errno.EFBIG: FULL, errno.EIO: FAULT,
          errno.EACCES: DENIED, errno.EPERM: DENIED, errno.EROFS: DENIED}
# SQLite's primary result codes (an extended code's low byte): FULL 13, IOERR 10, READONLY 8,
# PERM 3, CANTOPEN 14 (which of the three the folder says); CORRUPT and NOTADB are not here
_SQLITE = {13: FULL, 10: FAULT, 8: DENIED, 3: DENIED, 14: None}
_ADVICE = {FULL: "free space and rerun the same command",
           FAULT: "check the disk (and its free space), then rerun the same command",
           DENIED: "make the folder writable or choose another --out, then rerun"}
LOW_SPACE = 1 << 20  # bytes free below which a disk counts as full (SQLite's pages, a PNG)


def storage_kind(exc, folder=None):
    """FULL, FAULT or DENIED where ``exc`` is a failure of the storage rather than of the
    data, else None: an ``OSError`` by its errno, an ``sqlite3.Error`` by its result code.
    With the ``folder`` written to, whatever failed there (an I/O error, a file SQLite cannot
    open or read, a library's own error) is FULL or DENIED when its disk is full or cannot be
    written: SQLite reports a full disk as an I/O error where it maps its shared memory."""
    kind = _kind(exc)
    if folder is not None and kind in (None, FAULT):
        kind = _folder_state(folder) or kind
    return kind


def _kind(exc):
    if isinstance(exc, OSError):
        return _ERRNO.get(exc.errno)
    code = getattr(exc, "sqlite_errorcode", None)
    if code is None:
        return None
    return _SQLITE.get(code & 0xFF, None) or (FAULT if code & 0xFF in _SQLITE else None)


def _folder_state(folder):
    """FULL or DENIED where the disk of ``folder`` says so, else None."""
    try:
        st = os.statvfs(folder)
    except OSError:
        return None
    if st.f_flag & os.ST_RDONLY or not os.access(folder, os.W_OK | os.X_OK):
        return DENIED
    return FULL if st.f_bavail * st.f_frsize < LOW_SPACE else None


def storage_error(kind, what, exc, saved=""):
    """The ``StorageError`` of a failure of ``kind`` (``storage_kind``): one line naming
    ``what`` failed, the system's words (``exc``), what is ``saved``, and the advice."""
    detail = getattr(exc, "strerror", None) or str(exc).split("\n")[0]
    if detail == kind or getattr(exc, "sqlite_errorname", None):
        detail = getattr(exc, "sqlite_errorname", None) or detail  # SQLITE_IOERR_WRITE, ...
    saved = f"; {saved}" if saved else ""
    return StorageError(f"{what}: {kind} ({detail}){saved}; {_ADVICE[kind]}",
                        2 if kind == DENIED else 75)
