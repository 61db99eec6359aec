"""Open a run's netCDF file with only its complete frames.

A frame is complete once the writer has set ``frame_complete`` to 1 (after every other variable of
the record was written and synced; see :mod:`sphframe.output.writer`).  A record cut by a kill,
one still being written, or one beyond the end of a truncated file is left out, as is anything
after the first frame whose time does not increase.  Files of older versions (no
``frame_complete``) keep the frames with a set, increasing time.
"""
from __future__ import annotations

import os

import numpy as np

from ..errors import ScenarioError


def complete_frames(path: str) -> tuple[list[int], int]:
    """(indices of the complete frames, number of records) of a run file."""
    import netCDF4

    from .restart import complete_prefix

    with netCDF4.Dataset(path) as ds:
        n = len(ds.dimensions["time"]) if "time" in ds.dimensions else 0
        return complete_prefix(ds), n


def open_run(path, *, require_frames: bool = True, **kw):
    """``xarray.open_dataset(path)`` restricted to the complete frames.

    Raises :class:`ScenarioError` (one paragraph, exit 2 in the CLI) for a missing file, a file
    that is not netCDF, a file without particles, or (with ``require_frames``) one with no complete
    frame.  The dataset's attribute ``incomplete_frames_skipped`` says how many records were left out.
    """
    import xarray as xr

    path = str(path)
    if not os.path.exists(path):
        raise ScenarioError(f"the file '{path}' does not exist")
    if not os.path.isfile(path):
        raise ScenarioError(f"'{path}' is not a regular file")
    try:
        ds = xr.open_dataset(path, **kw)
    except Exception as exc:  # noqa: BLE001 - any reader failure is a user-facing 'cannot read'
        raise ScenarioError(f"cannot read '{path}' as a netCDF file ({type(exc).__name__}: {exc})") from None
    if "x" not in ds or "particle" not in ds.dims:
        ds.close()
        raise ScenarioError(f"'{path}' is not a sphframe run (no particle positions)")
    if "time" in ds.dims:
        try:
            keep, n = complete_frames(path)
        except Exception as exc:  # noqa: BLE001
            ds.close()
            raise ScenarioError(f"cannot read the frames of '{path}' ({type(exc).__name__}: {exc})") from None
        if len(keep) != n:
            ds = ds.isel(time=np.asarray(keep, dtype=int))
        ds.attrs["incomplete_frames_skipped"] = n - len(keep)
        if require_frames and not keep:
            ds.close()
            raise ScenarioError(f"'{path}' holds no complete frame ({n} record{'s' if n != 1 else ''}, none "
                                f"complete); it may be truncated or still being written")
    if "frame_complete" in ds:
        ds = ds.drop_vars("frame_complete")
    return ds
