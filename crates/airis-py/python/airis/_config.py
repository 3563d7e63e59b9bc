"""How the Python side hands scenario configs to the native core."""

from __future__ import annotations

import json
import math
import os
from typing import Any, Mapping, Optional, Tuple


def _jsonable(value: Any) -> Any:
    """Numpy scalars and arrays as plain Python values, for ``json.dumps``."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def _check_finite(value: Any, path: str) -> None:
    """Raises ``ValueError`` naming the first NaN or infinite float (JSON has none)."""
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{path}: {value}: must be finite")
    if isinstance(value, Mapping):
        for k, v in value.items():
            _check_finite(v, f"{path}.{k}" if path else str(k))
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _check_finite(v, f"{path}[{i}]")


def split_config(
    config: Any, overrides: Mapping[str, Any]
) -> Tuple[Optional[str], Optional[int], Optional[str], Optional[str]]:
    """``(path, users, config_json, overrides_json)`` for the native core.

    ``config`` is ``None`` (the paper's single-user scenario), a path to a TOML or
    JSON scenario file, or a dict with the fields of the Rust ``UavIrsConfig``
    (any subset; nested tables merge key by key). ``overrides`` are keyword
    arguments merged on top; the extra key ``users=n`` starts from ``n`` users at
    the default starts instead of one.
    """
    overrides = dict(overrides)
    users = overrides.pop("users", None)
    if users is not None and (isinstance(users, bool) or not isinstance(users, int)):
        raise ValueError(f"users: {users!r}: must be an integer from 1 to 8")
    if users is not None and not 1 <= users <= 8:
        raise ValueError(f"users: {users}: must be 1 to 8")
    path = None
    config_json = None
    if config is None:
        pass
    elif isinstance(config, (str, os.PathLike)):
        path = os.fspath(config)
    elif isinstance(config, Mapping):
        config = _jsonable(config)
        _check_finite(config, "")
        config_json = json.dumps(config)
    else:
        raise ValueError(
            f"config: {type(config).__name__}: must be None, a path to a TOML or JSON "
            "file, or a dict of UavIrsConfig fields"
        )
    overrides = _jsonable(overrides)
    _check_finite(overrides, "")
    overrides_json = json.dumps(overrides) if overrides else None
    return path, users, config_json, overrides_json
