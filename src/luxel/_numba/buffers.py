"""Large per-frame arrays, recycled from one render to the next.

A 1920x1080 frame needs about 50 MB of buffers (colour, depth, face, coverage), and a
big mesh as much again for its per-vertex and per-triangle tables. Memory that is new
to the process costs a page fault and the kernel's zeroing on first touch, even with huge pages: as
long as the rest of a small frame (docs/performance.md).
So, as a GL driver keeps its framebuffers, ``frame_buffers`` keeps the arrays of earlier
renders and hands one out again once nothing outside the pool refers to it any more
(its Frame, and every view of it, has been dropped). A Frame the caller keeps is never
touched again.
"""

import math
import sys
import threading

import numpy as np

SMALL = 1 << 20  # bytes: below this, plain allocation is as fast
ALIGN = 64  # bytes: every handed-out array starts on a cache line


def _aligned_view(buffer, shape, dtype):
    """An array of shape and dtype on bytes of ``buffer`` (uint8, at least ALIGN bytes more
    than it needs), starting on a cache line."""
    skip = -buffer.ctypes.data % ALIGN
    return buffer[skip:skip + math.prod(shape) * dtype.itemsize].view(dtype).reshape(shape)


def aligned_empty(shape, dtype=np.float64):
    """np.empty whose data start on a cache line (ALIGN bytes)."""
    dtype = np.dtype(dtype)
    return _aligned_view(np.empty(math.prod(shape) * dtype.itemsize + ALIGN, np.uint8),
                         tuple(shape), dtype)


class BufferPool:
    """Flat byte buffers, reused for arrays of at least half their size.

    ``empty(shape, dtype)`` is ``np.empty`` (uninitialised contents) from recycled
    memory. The pool holds at most ``max_bytes``; beyond that it forgets its oldest
    buffers (ones still in use stay valid: they are freed when their user drops them).
    """

    def __init__(self, max_bytes):
        self.max_bytes = max_bytes
        self._buffers = []  # uint8 (capacity,), least recently handed out first
        self._lock = threading.Lock()

    def _free(self, i):
        # References to an unused buffer: self._buffers and getrefcount's own argument.
        return sys.getrefcount(self._buffers[i]) == 2

    def empty(self, shape, dtype=np.float64):
        dtype = np.dtype(dtype)
        shape = (int(shape),) if isinstance(shape, (int, np.integer)) else tuple(shape)
        nbytes = math.prod(shape) * dtype.itemsize
        if nbytes < SMALL:
            return np.empty(shape, dtype)
        with self._lock:
            for i in range(len(self._buffers)):
                if nbytes <= self._buffers[i].nbytes - ALIGN <= 2 * nbytes and self._free(i):
                    buffer = self._buffers.pop(i)
                    break
            else:
                buffer = np.empty(nbytes + ALIGN, np.uint8)
                self._trim(self.max_bytes - buffer.nbytes)
            self._buffers.append(buffer)
            return _aligned_view(buffer, shape, dtype)

    def _trim(self, budget):
        """Forget the oldest buffers, free ones first, until the pool fits in ``budget``."""
        held = sum(b.nbytes for b in self._buffers)
        for want_free in (True, False):
            i = 0
            while held > budget and i < len(self._buffers):
                if self._free(i) == want_free:
                    held -= self._buffers.pop(i).nbytes
                else:
                    i += 1

    def held_bytes(self):
        with self._lock:
            return sum(b.nbytes for b in self._buffers)


frame_buffers = BufferPool(max_bytes=768 << 20)
