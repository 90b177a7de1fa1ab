"""``python -m luxel``: the same as the ``luxel`` command."""

from .cli import main

if __name__ == "__main__":
    main()
