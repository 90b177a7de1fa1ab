"""One compiled signature per kernel: Numba types a read-only array apart from a writable
one, so a kernel called with both compiles twice (seconds to a minute each, with a cold
cache). The DrawList's arrays are read-only (Scene.flatten caches them); a stage that
sometimes passes them on and sometimes passes a fresh array makes both read-only."""


def read_only(*arrays):
    """Read-only views of ``arrays`` (the same data), as a tuple."""
    views = []
    for a in arrays:
        view = a.view()
        view.flags.writeable = False
        views.append(view)
    return tuple(views)
