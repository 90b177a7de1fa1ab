"""The ``luxel`` commands, one module a group of them; luxel.cli adds them to its group.

- ``options``: the options several commands share (``_OPTIONS``), the output's checks;
- ``progress``: spinners and bars on a terminal, the first run's compile hint;
- ``scenes``: loading a scene or mesh file; ``luxel info`` and ``luxel view``;
- ``stills``: ``luxel demo`` and ``luxel render``;
- ``figures``: ``luxel explain`` and ``luxel plot-transforms``;
- ``animation``: ``luxel animate``.
"""
