"""``python -m postproc``: the same command as ``postproc``."""

from .cli import main

if __name__ == "__main__":
    main()
