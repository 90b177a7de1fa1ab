"""Ray tracing (SPEC §6): ray-primitive intersection, a binned-SAH BVH, the Whitted tracer.

- `luxel.raytrace.intersect` — ``ray_triangle``, ``ray_sphere``, ``ray_box`` (3-tuples).
- `luxel.raytrace.bvh`       — ``build_bvh`` and the ``closest_hit`` / ``any_hit`` queries.
- `luxel.raytrace.trace`     — the Whitted tracer over those.
"""
