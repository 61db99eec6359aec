"""``python -m sphframe``: the ``sphframe`` command (the code this interpreter imports)."""
from .cli.app import main

if __name__ == "__main__":
    main()
