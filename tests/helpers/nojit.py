"""The kernels run as plain Python (NUMBA_DISABLE_JIT=1) beside the compiled ones."""

import os
import subprocess
import sys

import numpy as np


def with_and_without_jit(script, tmp_path, name, timeout=600):
    """(plain Python's result, the compiled kernels' result) of ``script``, the text of a
    module whose ``run(path)`` saves one array to ``path`` (.npy): run in a subprocess with
    NUMBA_DISABLE_JIT=1 (Numba reads it once, at import), then in this process."""
    file = tmp_path / f"{name}.py"
    file.write_text(script)
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    nojit = tmp_path / "nojit.npy"
    subprocess.run([sys.executable, str(file), str(nojit)], check=True, env=env,
                   timeout=timeout, cwd=str(tmp_path))
    namespace = {}
    exec(compile(script, name, "exec"), namespace)
    jit = tmp_path / "jit.npy"
    namespace["run"](str(jit))
    return np.load(nojit), np.load(jit)
