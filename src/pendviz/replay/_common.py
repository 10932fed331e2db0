"""What both readers share."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from ..errors import InputError
from ..solve import FAILED, SUCCESS, Trajectory


class ReplayError(InputError):
    """A file that cannot be read as a pendviz recording (an :class:`InputError`: one line, exit
    code 2 from the command line).

    Parameters
    ----------
    message : str
        The file and what is wrong with it.
    """


def trajectory(
    info: dict[str, Any],
    t: np.ndarray,
    y: np.ndarray,
    qd: np.ndarray,
    *,
    path: str,
    recovered: bool,
    warnings: list[str],
    extra: dict[str, Any],
) -> Trajectory:
    names = tuple(json.loads(info["state_names"]))
    coords = tuple(json.loads(info["coordinates"]))
    status = SUCCESS
    message = f"replayed {len(t)} samples from {path}"
    if recovered:
        message += " (recovered from a file without footer)"
        status = FAILED
    return Trajectory(
        t=t,
        y=y,
        q=y[:, : len(coords)].copy(),
        qd=qd,
        names=names,
        coordinates=coords,
        model_id=info["model"],
        parameters=json.loads(info["parameters"]),
        status=status,
        message=message,
        nfev=0,
        method=json.loads(info.get("solver", "{}")).get("method", ""),
        settings=json.loads(info.get("solver", "{}")),
        time_unit=info.get("time_unit", ""),
        extra={
            "file": path,
            "recovered": recovered,
            "warnings": warnings,
            "initial_state": json.loads(info.get("initial_state", "[]")),
            "version": info.get("version", ""),
            "reference": json.loads(info.get("extra", "{}")).get("reference", ""),
            "model_file": json.loads(info.get("extra", "{}")).get("model_file"),
            **extra,
        },
    )
