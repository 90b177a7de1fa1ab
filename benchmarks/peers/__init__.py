"""The peers luxel is measured against, one module each, imported only when present.

Each module has ``available() -> (ok, version or why not)``; none installs anything.
"""

import importlib

INSTALL = {
    "llvmpipe": "pip install moderngl && apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri",
    "povray": "apt-get install -y povray",
    "embree": "pip install embreex",
}
WHAT = {
    "llvmpipe": "Mesa llvmpipe (OpenGL on the CPU) via moderngl, EGL",
    "povray": "POV-Ray 3.7",
    "embree": "Intel Embree via embreex",
}


def status():
    """{name: (module or None, version or why missing)} for every peer."""
    found = {}
    for name in INSTALL:
        try:
            module = importlib.import_module(f"{__name__}.{name}")
            ok, info = module.available()
        except Exception as exc:  # a peer that cannot even be imported is simply missing
            ok, info = False, f"{type(exc).__name__}: {exc}"
        found[name] = (module if ok else None, info)
    return found
