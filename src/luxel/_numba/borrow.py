"""Borrowed array views: the ray tracer's per-ray calls without reference counting.

Every time compiled Numba code passes an array to a function it does not inline, the
callee increments and later decrements the array's reference count — an atomic
read-modify-write on memory that both threads share. The tracer's per-ray helpers take
the scene's ~25 arrays (the geometry tuple, materials, lights, textures), so a pixel
of the glass-sphere scene spent much of its time in those atomics (``NRT_incref`` /
``NRT_decref`` in a ``perf`` profile: docs/performance.md).

``borrow(x)`` returns the same arrays (an array, or a tuple of arrays and scalars,
nested) as *views without an owner* (a null meminfo): the same data, shape and strides,
but reference counting them does nothing. A borrowed view must not outlive the arrays
it was made from — the tracer makes them at the top of a parallel loop's body from that
loop's own arguments, and drops them at the end of it. Never return one to Python.

As plain Python (``NUMBA_DISABLE_JIT=1``) ``borrow`` is the identity.
"""

from numba import types
from numba.extending import intrinsic, overload
from numba.np.arrayobj import populate_array


def borrow(x):
    """x (an array, or a tuple of arrays and scalars) as views that are not counted."""
    return x


def _borrowed(context, builder, ty, value):
    if isinstance(ty, types.Array):
        source = context.make_array(ty)(context, builder, value=value)
        view = context.make_array(ty)(context, builder)
        # meminfo=None: a null meminfo (and a null parent), so no one owns the view
        populate_array(view, data=source.data, shape=source.shape, strides=source.strides,
                       itemsize=source.itemsize, meminfo=None)
        return view._getvalue()
    if isinstance(ty, types.BaseTuple):
        items = [_borrowed(context, builder, t, builder.extract_value(value, i))
                 for i, t in enumerate(ty)]
        return context.make_tuple(builder, ty, items)
    return value  # scalars and other plain values are copied as they are


def _borrowable(ty):
    """Arrays, numbers and booleans, or tuples of them: what ``borrow`` takes."""
    if isinstance(ty, types.BaseTuple):
        return all(_borrowable(t) for t in ty)
    return isinstance(ty, (types.Array, types.Number, types.Boolean))


@intrinsic
def _borrow(typingctx, x):
    if not _borrowable(x):
        return None

    def codegen(context, builder, signature, args):
        return _borrowed(context, builder, signature.args[0], args[0])

    return x(x), codegen


@overload(borrow, inline="always")
def _borrow_jit(x):
    def impl(x):
        return _borrow(x)
    return impl
