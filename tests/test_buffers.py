"""The frame-buffer pool: memory is handed out again only once nobody refers to it."""

import gc

import numpy as np

import luxel as lx
from luxel._numba.buffers import ALIGN, SMALL, BufferPool, aligned_empty

SHAPE = (600, 700)  # int32: 1.6 MiB, above the pool's SMALL threshold


def address(a):
    return a.__array_interface__["data"][0]


def test_freed_memory_is_reused_and_held_memory_is_not():
    pool = BufferPool(max_bytes=64 << 20)
    a = pool.empty(SHAPE, np.int32)
    first = address(a)
    b = pool.empty(SHAPE, np.int32)  # a is alive: new memory
    assert not np.shares_memory(a, b)
    del a
    gc.collect()
    c = pool.empty(SHAPE, np.float32)  # same size, other dtype: a's memory again
    assert address(c) == first and c.shape == SHAPE and c.dtype == np.float32
    assert address(c) % 64 == 0


def test_a_view_keeps_its_buffer_in_use():
    pool = BufferPool(max_bytes=64 << 20)
    a = pool.empty(SHAPE, np.int32)
    column = a[:, 3]  # only a view survives
    del a
    b = pool.empty(SHAPE, np.int32)
    assert not np.shares_memory(column, b)


def test_sizes_match_within_a_factor_of_two_and_small_arrays_bypass_the_pool():
    pool = BufferPool(max_bytes=64 << 20)
    big = pool.empty((4 << 20,), np.uint8)
    del big
    quarter = pool.empty((1 << 20,), np.uint8)  # the free 4 MiB buffer is too big for it
    assert len(pool._buffers) == 2
    half = pool.empty((2 << 20,), np.uint8)  # ... but not for this one
    assert len(pool._buffers) == 2 and not np.shares_memory(quarter, half)
    small = pool.empty((SMALL // 8 - 1,), np.float64)
    assert small.base is None  # plain np.empty
    assert len(pool._buffers) == 2


def test_the_pool_forgets_its_oldest_buffers_beyond_its_budget():
    pool = BufferPool(max_bytes=5 << 20)
    held = [pool.empty((2 << 20,), np.uint8) for _ in range(4)]
    assert pool.held_bytes() <= (5 << 20)
    assert all(h.size == 2 << 20 for h in held)
    held[0][:] = 1
    held[3][:] = 2
    assert held[0][0] == 1  # forgotten buffers stay valid for their users


def test_frames_kept_by_the_caller_are_never_overwritten():
    scene = lx.Scene()
    scene.add(lx.primitives.sphere(), lx.Material(diffuse=(0.8, 0.2, 0.2)))
    scene.add_light(lx.PointLight(position=(2, 2, 2)))
    near = lx.render(scene, lx.Camera(eye=(0, 0, 3)), 640, 480)
    kept = near.color.copy(), near.depth.copy(), near.face_id.copy()
    far = lx.render(scene, lx.Camera(eye=(0, 0, 6)), 640, 480)
    for a, b in zip((near.color, near.depth, near.face_id), (far.color, far.depth, far.face_id)):
        assert not np.shares_memory(a, b)
    np.testing.assert_array_equal(near.color, kept[0])
    np.testing.assert_array_equal(near.depth, kept[1])
    np.testing.assert_array_equal(near.face_id, kept[2])
    del far
    gc.collect()
    again = lx.render(scene, lx.Camera(eye=(0, 0, 6)), 640, 480)
    assert not np.shares_memory(again.color, near.color)
    assert (again.face_id >= 0).sum() < (near.face_id >= 0).sum()


def test_aligned_empty_starts_on_a_cache_line():
    for shape in ((1, 8), (37, 8), (5, 3, 2)):
        for _ in range(5):
            a = aligned_empty(shape, np.float32)
            assert a.shape == shape and a.dtype == np.float32 and a.ctypes.data % ALIGN == 0
            assert a.flags.c_contiguous and a.flags.writeable
