"""luxel's benchmarks. ``python -m benchmarks`` runs luxel side by side with peers
(llvmpipe, POV-Ray, Embree; see benchmarks/peers); raster.py and raytrace.py time luxel alone."""
