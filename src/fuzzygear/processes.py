"""What a process started by this one does first, so that it lives and dies with it: the
study's workers and the output helpers alike (Linux; elsewhere as far as it can); and how the
command's own process takes SIGTERM, as it takes Ctrl-C.

Signals: the command's process turns SIGTERM (what ``timeout``, ``docker stop``, systemd and
batch schedulers send) into ``Terminated``, a ``KeyboardInterrupt``, so that every path that
saves and says what is saved on Ctrl-C does so on SIGTERM too, and exits 143 (128 + 15; Ctrl-C
130). The processes it starts ignore both signals: the command stops them (``stop_pool``)
once it has said what is saved, and a worker that took a signal meant for its parent's group
would lose its chunk to a traceback.

Lifetime: a helper forked from the command's process dies with it by ``PR_SET_PDEATHSIG``
(``die_with_parent``). A pool's workers are forked by a fork server, not by it, so each
watches a pipe whose writing end only the command's process holds (``parent_watch``,
``watch_parent``): when that process ends, however it ends (SIGKILL included), the kernel
closes the pipe and the worker ends itself, and its CalculiX children with it
(``pdeathsig_child``).
"""

import os
import signal
import threading
from contextlib import contextmanager


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the command's process is when it comes (``take_sigterm``)."""


def interruption(exc):
    """The ``KeyboardInterrupt`` (Ctrl-C, or ``Terminated``: SIGTERM) that ``exc`` stands for:
    itself, or the one a compiled (numba) call wrapped in a ``SystemError`` ("returned a
    result with an exception set") when the signal's handler ran in one of its callbacks;
    None for any other error."""
    while exc is not None:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        exc = exc.__cause__ or exc.__context__
    return None


def stop_code(exc) -> int:
    """The exit code of a command stopped by ``exc``: 143 for SIGTERM, 130 for Ctrl-C."""
    return 128 + (signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT)


def stop_words(exc) -> str:
    """How the one line of a stopped command begins."""
    return "stopped by SIGTERM" if isinstance(exc, Terminated) else "interrupted"


def take_sigterm():
    """In the command's process: SIGTERM raises ``Terminated`` where the main thread is. A
    second SIGTERM while the first is handled (committing, stopping the workers) is ignored;
    SIGKILL is what stops a command at once."""

    def handler(signum, frame):
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        raise Terminated()

    signal.signal(signal.SIGTERM, handler)


def ignore_interrupt():
    """In a worker or helper: Ctrl-C goes to the whole foreground process group and SIGTERM,
    from systemd or ``kill`` of a group, to every process of it; the command (the parent)
    handles them and stops its workers. A worker that took one would print a traceback and
    lose its chunk, or, dead, make the command count its chunk as failed."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


_PR_SET_PDEATHSIG = 1
_HELD = []  # the writing ends of the pipes this process's workers watch (``parent_watch``)


def _prctl():
    try:
        import ctypes

        return ctypes.CDLL("libc.so.6", use_errno=True).prctl
    except (OSError, AttributeError):
        return None


def die_with_parent():
    """A helper process (figures, outputs) must not outlive a killed command (Linux; elsewhere
    a no-op), and leaves Ctrl-C and SIGTERM to the command. PR_SET_PDEATHSIG fires when the
    thread that forked this process ends: the command's main thread, which ends with it. The
    pipes the command's workers watch are closed here, so that only the command holds them."""
    ignore_interrupt()
    parent = os.getppid()
    prctl = _prctl()
    if prctl is not None:
        prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() != parent:  # the parent died before the call took effect
            os._exit(1)
    for conn in _HELD:
        conn.close()
    _HELD.clear()


def parent_watch():
    """(reading end, writing end) of a pipe for a pool's workers to watch (``watch_parent``):
    pass the reading end to each worker (``initargs``: it travels through the fork server as
    a file descriptor) and keep the writing end open, in this process only, until the pool is
    shut down; close it then (``close_watch``)."""
    import multiprocessing as mp

    reader, writer = mp.Pipe(duplex=False)
    _HELD.append(writer)
    return reader, writer


def close_watch(writer):
    """Close a ``parent_watch`` writing end: the workers still watching it end."""
    if writer in _HELD:
        _HELD.remove(writer)
    writer.close()


def watch_parent(reader):
    """In a pool's worker: end this process when ``reader`` (a ``parent_watch`` reading end)
    reaches its end, that is when the command's process has ended or closed it. A daemon
    thread waits on it; the worker's own tasks run as before."""

    def wait():
        try:
            reader.poll(None)  # nothing is ever sent: it returns at the end of the pipe
        except OSError:
            pass
        os._exit(1)

    threading.Thread(target=wait, name="parent-watch", daemon=True).start()


def worker_start(reader, then=None, args=()):
    """A pool's initializer: ignore the command's signals, watch its process (``reader``),
    then run ``then(*args)`` if given."""
    ignore_interrupt()
    watch_parent(reader)
    if then is not None:
        then(*args)


@contextmanager
def process_pool(workers, context=None, initializer=None, initargs=()):
    """A ``ProcessPoolExecutor`` of ``workers`` processes (``context``: a multiprocessing
    context) for the ``with`` block, whose workers ignore the command's signals, run
    ``initializer(*initargs)``, and end with the command's process however it ends. A block
    left by an exception (a signal's included) kills them rather than waiting for their
    tasks; one left normally waits, as ``ProcessPoolExecutor`` does."""
    from concurrent.futures import ProcessPoolExecutor

    reader, writer = parent_watch()
    ex = ProcessPoolExecutor(workers, mp_context=context, initializer=worker_start,
                             initargs=(reader, initializer, initargs))
    stopped = False
    try:
        yield ex
    except BaseException:
        stopped = True
        stop_pool(ex)
        raise
    finally:
        # once stopped, its workers are dead: a pool thread still reading a result one of
        # them left half-sent would be waited for for ever
        ex.shutdown(wait=not stopped, cancel_futures=True)
        close_watch(writer)
        reader.close()


def pdeathsig_child():
    """For ``subprocess``'s ``preexec_fn``: the child (CalculiX) gets SIGKILL when the thread
    that started it ends, with its process (a worker killed by the command, or the command
    itself killed). Only an async-signal-safe system call runs between fork and exec."""
    if _PDEATHSIG is not None:
        _PDEATHSIG(_PR_SET_PDEATHSIG, signal.SIGKILL)


_PDEATHSIG = _prctl()  # looked up once here: a child between fork and exec must not import


def stop_pool(ex):
    """Stop the ``ProcessPoolExecutor`` ``ex`` now: its queued tasks dropped, its workers
    killed (their running tasks are lost; every result already returned has been kept by the
    caller) rather than waited for (a CalculiX run takes minutes), and its own thread ended."""
    # ``_executor_manager_thread``, ``_processes`` and ``_result_queue`` are the executor's
    # own: there is no public way to stop a task that has started
    manager = getattr(ex, "_executor_manager_thread", None)
    procs = list((getattr(ex, "_processes", None) or {}).values())
    writer = getattr(getattr(ex, "_result_queue", None), "_writer", None)
    hook = threading.excepthook
    threading.excepthook = _quiet_cancelled(hook)
    try:
        # first told to shut down, the executor's thread drops the cancelled tasks before it
        # finds its workers dead (Python 3.11 fails on a cancelled one there)
        ex.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            try:
                proc.kill()
            except (OSError, ValueError, AttributeError):
                pass
        for proc in procs:
            proc.join(5.0)
        # a worker killed while it sent a result left part of it in the results' pipe, and
        # the executor's thread would wait for the rest for ever, as this process holds the
        # pipe's writing end: closed, the read ends and the pool is found broken
        if writer is not None:
            writer.close()
        if manager is not None:
            manager.join(5.0)
    finally:
        threading.excepthook = hook


def _quiet_cancelled(hook):
    """``threading.excepthook`` less the error Python 3.11's pool thread raises where a task
    it finds broken had been cancelled (``Future.set_exception`` on it): nothing is lost."""
    from concurrent.futures import InvalidStateError

    def quiet(args):
        if not (isinstance(args.exc_value, InvalidStateError)
                and type(args.thread).__name__ == "_ExecutorManagerThread"):
            hook(args)

    return quiet
