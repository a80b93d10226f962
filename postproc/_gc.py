"""Python's cyclic garbage collector paused while a large part's many long-lived objects are
made (a drawing's 10⁵ segments and ezdxf's entities, a report's 10⁵ row dicts): none of them
is in a cycle, and each collection a batch of new objects starts walks the whole heap again
(a quarter to a half of those stages' time). What became garbage is collected afterwards, as
usual; the collector's state is restored."""

from __future__ import annotations

import contextlib
import gc


@contextlib.contextmanager
def collector_paused():
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
