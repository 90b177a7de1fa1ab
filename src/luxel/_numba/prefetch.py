"""Software prefetch: start loading a row of an array before a kernel needs it.

Shading and rasterizing read each face's corners out of the per-vertex tables (clip
coordinates, positions, normals, window coordinates): three rows chosen by an index,
which the CPU cannot predict. On the dragon the corners of neighbouring pixels lie far
apart in those tables, so a fragment mostly waits on memory, much less so when the
kernel asks for the rows of the fragment AHEAD places on while it computes this one (on
a small mesh, whose corners stay in cache, it makes no difference: docs/performance.md).

``prefetch(a, i)`` hints that row ``i`` of ``a`` (its first element) will be read soon:
the ``llvm.prefetch`` intrinsic, which never faults, whatever the address. As plain
Python (``NUMBA_DISABLE_JIT=1``) it does nothing.
"""

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, overload

AHEAD = 12  # how many fragments or triangles ahead the kernels prefetch


def prefetch(a, i):
    """Hint that row i of array a will be read soon (nothing in plain Python)."""
    return None


@intrinsic
def _prefetch(typingctx, a, i):
    if not isinstance(a, types.Array) or not isinstance(i, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        array_type = signature.args[0]
        array = context.make_array(array_type)(context, builder, args[0])
        index = [context.cast(builder, args[1], signature.args[1], types.intp)]
        index += [context.get_constant(types.intp, 0)] * (array_type.ndim - 1)
        pointer = cgutils.get_item_pointer(context, builder, array_type, array, index,
                                           wraparound=False)
        int32 = ir.IntType(32)
        function = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [cgutils.voidptr_t, int32, int32, int32]),
            "llvm.prefetch.p0")
        # read (0), keep in all cache levels (3), data cache (1)
        builder.call(function, [builder.bitcast(pointer, cgutils.voidptr_t), int32(0), int32(3),
                                int32(1)])
        return context.get_dummy_value()

    return types.void(a, i), codegen


@overload(prefetch, inline="always")
def _prefetch_jit(a, i):
    def impl(a, i):
        _prefetch(a, i)
    return impl


def prefetch_corners(table, faces, f):
    """prefetch the rows of table (V, ...) at the three corners of face f (faces (F, 3))."""
    prefetch(table, faces[f, 0])
    prefetch(table, faces[f, 1])
    prefetch(table, faces[f, 2])


@overload(prefetch_corners, inline="always")
def _prefetch_corners_jit(table, faces, f):
    def impl(table, faces, f):
        _prefetch(table, faces[f, 0])
        _prefetch(table, faces[f, 1])
        _prefetch(table, faces[f, 2])
    return impl
