"""``python -m luxel``: the same as the ``luxel`` command."""

from .cli import run

if __name__ == "__main__":
    run()
