"""``python -m vfoadr``: the ``vfoadr`` console script."""

from .cli import console

if __name__ == "__main__":
    console()
