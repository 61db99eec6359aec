"""The ``sphframe`` command line (typer).

``main`` (the ``sphframe`` entry point) writes the first line of a ``sphframe run`` before it imports
the command line itself (typer, numpy; :mod:`sphframe.cli.early`), then runs it; ``app`` is the typer
application (imported on first use).
"""


def main():
    from . import early

    early.announce()
    from .app import main as _main

    _main()


def __getattr__(name):
    if name == "app":
        from .app import app

        return app
    raise AttributeError(f"module 'sphframe.cli' has no attribute {name!r}")


__all__ = ["app", "main"]
