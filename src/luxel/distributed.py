"""Frames rendered on a Dask cluster (``luxel animate --workers N | --scheduler ADDRESS``).

    connect(workers=2)                    # a distributed.LocalCluster: N processes, 127.0.0.1
    connect(scheduler="tcp://host:8786")  # an existing cluster
    warm(client, data, frame, ...)        # compile (or load) the kernels on every worker
    for frame, pixels in render_frames(client, scene, frames, ...): ...
    for pixels in render_bands(client, scene, bands, ...): ...   # one still's rows, in order

The loaded Scene — its meshes and textures are arrays inside it, so the workers need no
shared disk and no copy of the files — is scattered to every worker once
(``Client.scatter(broadcast=True)``; on a cluster of its own luxel turns off Dask's active
memory manager, which would drop the copies no task waits for yet; on an existing
cluster that runs it, a worker fetches the scene from another when it needs it); each frame is one task that takes it and returns the
frame's uint8 pixels, and the results stream back as they finish (``as_completed``) for
the client to write. A worker that dies loses only the frames it was rendering: the
scheduler runs them again elsewhere (and the scene is fetched again from a worker that
holds it by any worker that joins). Workers render through the same function as a local
run (``animation.render_frame``), so a frame is the same bits wherever it was made.

One large still (``luxel render --workers N | --scheduler ADDRESS``) is split into bands
of rows: each band is a task rendered through its rows of the frame (``lx.render(...,
rows=...)``: bit for bit those rows of a local render) that returns its uint8 pixels, and
``render_bands`` yields them in order for the client to encode into the PNG as they come;
it keeps at most a few bands per worker in flight, so neither the client nor a worker ever
holds the whole frame.

Numba compiles luxel's kernels once per machine: ``warm`` has one worker of each host
render the first frame (it compiles the kernels, or loads them from the cache on disk:
the package's ``__pycache__`` or NUMBA_CACHE_DIR, which the workers of one host share),
and only then the other workers a tiny frame (they load the kernels from that cache),
and reports how long each took. (Numba compiles a kernel at its first call: one that only
some frames call, such as clipping's for a frame where a triangle crosses the near
plane, still compiles where such a frame first comes, once per host if the cache folder
is shared.)
"""

import time

from .errors import LuxelError

CONNECT_TIMEOUT = 3.0  # seconds to reach a scheduler before giving up


def connect(workers=None, scheduler=None, timeout=CONNECT_TIMEOUT):
    """(client, cluster): a Client of a new LocalCluster of ``workers`` processes on
    127.0.0.1 (cluster is then to be closed after the client), or of the existing
    scheduler at ``scheduler`` (cluster None). LuxelError, within ``timeout`` seconds, when
    the scheduler cannot be reached."""
    import logging

    import dask
    from distributed import Client, LocalCluster

    if (workers is None) == (scheduler is None):
        raise LuxelError("give --workers N or --scheduler ADDRESS, not both")
    if scheduler is not None:
        try:
            return Client(scheduler, timeout=timeout, set_as_default=False), None
        except (OSError, TimeoutError, ValueError) as exc:
            reason = " ".join(str(exc).split()) or type(exc).__name__
            raise LuxelError(f"cannot reach the Dask scheduler at {scheduler} within "
                             f"{timeout:g} s: {reason}") from None
    # The active memory manager would drop the broadcast copies of the scene that no
    # task waits for yet, and workers would fetch it again from each other.
    with dask.config.set({"distributed.scheduler.active-memory-manager.start": False}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None,
                               silence_logs=logging.ERROR)
    return Client(cluster, set_as_default=False), cluster


def close(client, cluster):
    """Close the client, then the cluster it started (if any)."""
    client.close()
    if cluster is not None:
        cluster.close()


def _warm_task(scene, frame, camera, label, srgb, options, full):
    """On a worker: render ``frame`` (at 8x8 unless ``full``) → (host, seconds, whether the
    shading kernel had to be compiled, the pixels when ``full``)."""
    import socket

    from ._numba import jitcache as _jitcache
    from .animation import render_frame
    from .raster.shade import SHADERS, SHADING_MODES

    kernel = None
    if options.get("renderer", "raster") == "raster":
        kernel = SHADERS[SHADING_MODES[options.get("shading", "phong")]]
    start = time.perf_counter()
    cold = kernel is not None and not _jitcache.compiled(kernel)
    small = {} if full else {"width": 8, "height": 8, "rows": None}
    pixels = render_frame(scene, frame, camera, label, srgb, **{**options, **small})
    return socket.gethostname(), time.perf_counter() - start, cold, pixels if full else None


def warm(client, scene_data, frame, camera, label, srgb, options):
    """Load luxel's kernels on every worker (see the module docstring): one worker per
    host renders ``frame`` itself first (compiling what a frame of this size needs into
    the host's cache), then the others a tiny frame at once (loading them from it).
    Returns ([(worker address, host, seconds, compiled)], the pixels of ``frame``) (the
    pixels of the last host to finish, all the same)."""
    workers = client.scheduler_info(n_workers=-1)["workers"]
    by_host = {}
    for address, info in workers.items():
        by_host.setdefault(info.get("host", address), []).append(address)
    report, pixels = [], None

    def run(addresses, full):
        nonlocal pixels
        futures = [client.submit(_warm_task, scene_data, frame, camera, label, srgb, options,
                                 full, workers=[a], allow_other_workers=False, pure=False)
                   for a in addresses]
        for a, f in zip(addresses, futures):
            host, seconds, cold, px = f.result()
            report.append((a, host, seconds, cold))
            pixels = px if px is not None else pixels

    run([hosts[0] for hosts in by_host.values()], True)
    run([a for hosts in by_host.values() for a in hosts[1:]], False)
    return report, pixels


def _frame_task(scene, frame, camera, label, srgb, options):
    from .animation import render_frame

    return frame, render_frame(scene, frame, camera, label, srgb, **options)


def scatter_scene(client, scene):
    """The scene on every worker, once: a future the frame tasks take."""
    return client.scatter(scene, broadcast=True, hash=False)


def render_frames(client, scene_data, frames, camera=None, label="scene", srgb=False,
                  **options):
    """Yield (frame, uint8 pixels) for every frame in ``frames`` as the workers finish
    them (any order); ``scene_data`` is scatter_scene's future, ``options`` lx.render's.
    A LuxelError on a worker (a frame whose camera degenerates, ...) is raised here."""
    from distributed import as_completed

    futures = [client.submit(_frame_task, scene_data, k, camera, label, srgb, options,
                             pure=False, key=f"luxel-frame-{k}-{time.monotonic_ns()}")
               for k in frames]
    try:
        for future in as_completed(futures, loop=client.loop):
            yield future.result()
            future.release()
    finally:
        client.cancel(futures)


def _band_task(scene, frame, camera, label, srgb, options, rows):
    from .animation import render_frame

    return render_frame(scene, frame, camera, label, srgb, rows=rows, **options)


def render_bands(client, scene_data, bands, frame=None, camera=None, label="scene", srgb=False,
                 ahead=None, **options):
    """Yield the uint8 pixels of each band (first, end) of ``bands`` of one frame (``frame``
    of the scene's animation, None: the scene itself), in order, rendered by the workers;
    ``scene_data`` is scatter_scene's future, ``options`` lx.render's. At most ``ahead``
    bands (default two per worker) are in flight or done but not yet taken, so the client
    holds one band at a time and the workers a few. A worker that dies costs only its
    bands in flight (Dask runs them again)."""
    from collections import deque

    if ahead is None:
        ahead = 2 * max(1, len(client.scheduler_info(n_workers=-1)["workers"]))
    todo, queue = iter(bands), deque()
    stamp = time.monotonic_ns()

    def submit():
        for rows in todo:
            queue.append(client.submit(_band_task, scene_data, frame, camera, label, srgb,
                                       options, rows, pure=False,
                                       key=f"luxel-band-{rows[0]}-{stamp}"))
            return

    try:
        for _ in range(ahead):
            submit()
        while queue:
            future = queue.popleft()
            pixels = future.result()
            future.release()
            submit()
            yield pixels
    finally:
        client.cancel(list(queue))
