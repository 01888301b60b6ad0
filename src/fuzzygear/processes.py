"""What a process started by this one does first, so that it lives and dies with it: the
study's workers and the output helpers alike (Linux; elsewhere as far as it can)."""


def ignore_interrupt():
    """In a worker: Ctrl-C goes to the whole foreground process group, and the study (the
    parent) handles it; a worker that took it would print a traceback and lose its chunk."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def die_with_parent():
    """A helper process (figures, outputs) must not outlive a killed study (Linux; elsewhere a
    no-op), and leaves Ctrl-C to the study."""
    ignore_interrupt()
    try:
        import ctypes
        import signal

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
