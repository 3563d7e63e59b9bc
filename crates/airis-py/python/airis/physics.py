"""The airis channel and energy models on numpy arrays.

For wireless researchers who want the model without the MDP. Positions are in
metres, angles in radians, rates in bit/s, powers in watts. Arguments broadcast:
a single ``(3,)`` position pairs with every row of a ``(K, 3)`` array. ``channel``
and ``energy`` are dicts of ``ChannelConfig`` / ``PropulsionConfig`` fields
(defaults: the paper's, ``docs/model.md``); an unknown or invalid field raises
``ValueError`` naming it.

Equations (paper numbering; ``docs/model.md`` has the corrected forms):
``steering_vectors`` Eqs. (1)-(2); ``links`` Eqs. (1)-(2) with path loss and
fading; ``phase_control`` Eq. (15); ``cascaded_gain`` Eq. (3); ``rate`` Eqs.
(4)-(5); ``propulsion_power`` Eq. (9).

The IRS as built (``channel={"irs": {...}}``, docs/model.md "The IRS as built"):
``bits`` rounds every phase to ``2**bits`` levels; ``reflection={"model":
"practical", ...}`` makes each element's amplitude depend on its phase
(Abeywickrama et al. 2020); ``csi_error_variance`` aligns the phases to channel
estimates with that normalised error, drawn from a stream of ``seed``. ``reflection``
gives the diagonal that a set of phases becomes on that hardware.
"""

from __future__ import annotations

import json
from typing import Any, Mapping, Optional

import numpy as np

from . import _airis
from ._config import _jsonable

__all__ = [
    "steering_vectors",
    "links",
    "phase_control",
    "cascaded_gain",
    "reflection",
    "rate",
    "propulsion_power",
    "default_scenario",
]


def _json(cfg: Optional[Mapping[str, Any]], name: str) -> Optional[str]:
    if cfg is None:
        return None
    if not isinstance(cfg, Mapping):
        raise ValueError(f"{name}: {type(cfg).__name__}: must be None or a dict of config fields")
    return json.dumps(_jsonable(cfg))


def _rows3(*arrays):
    """Broadcasts ``(3,)`` / ``(K, 3)`` arrays to a common ``(K, 3)``."""
    out = []
    for a in arrays:
        a = np.asarray(a, dtype=np.float64)
        if a.ndim == 1:
            a = a[None, :]
        out.append(a)
    k = max(a.shape[0] for a in out)
    return [np.ascontiguousarray(np.broadcast_to(a, (k, a.shape[1]))) for a in out]


def steering_vectors(directions, channel: Optional[Mapping[str, Any]] = None) -> np.ndarray:
    """UPA steering vectors ``(K, M)`` (complex) towards ``directions`` ``(K, 3)``, the
    vectors from the IRS to the nodes (normalised here)."""
    (d,) = _rows3(directions)
    return _airis.steering_vectors(d, _json(channel, "channel"))


def links(irs, nodes, los=True, channel: Optional[Mapping[str, Any]] = None, seed: int = 0) -> np.ndarray:
    """Channel vectors ``(K, M)`` of the hops from ``irs`` to ``nodes`` (positions,
    ``(K, 3)``) with line of sight ``los`` (bool or ``(K,)``): path loss times the
    steering vector, with the config's fading drawn from ``seed``. A hop the
    path-loss model rules out is zero."""
    i, n = _rows3(irs, nodes)
    los = np.broadcast_to(np.asarray(los, dtype=bool), (i.shape[0],)).tolist()
    return _airis.links(i, n, los, _json(channel, "channel"), int(seed))


def phase_control(source, irs, users, mode: str = "geometric", channel=None, seed: int = 0) -> np.ndarray:
    """IRS phases ``(K, M)`` in radians that ``mode`` (``"geometric"``, paper Eq. 15;
    ``"csi_optimal"``; ``"zero"``) sets for each source-IRS-user triple, both hops
    in line of sight, fading drawn from ``seed``."""
    s, i, u = _rows3(source, irs, users)
    return _airis.phase_control(s, i, u, mode, _json(channel, "channel"), int(seed))


def cascaded_gain(g, phases, h, channel: Optional[Mapping[str, Any]] = None) -> np.ndarray:
    """``c = g^T diag(beta(phases) exp(j phases)) h`` per row (``(K,)`` complex) of the
    channel rows ``g`` and ``h`` (``(K, M)`` complex) and ``phases`` (``(K, M)``
    radians), on the IRS hardware of ``channel`` (ideal by default: ``beta = 1``)."""
    g = np.atleast_2d(np.asarray(g, dtype=np.complex128))
    h = np.atleast_2d(np.asarray(h, dtype=np.complex128))
    p = np.atleast_2d(np.asarray(phases, dtype=np.float64))
    return _airis.cascaded_gains(
        np.ascontiguousarray(g), np.ascontiguousarray(p), np.ascontiguousarray(h), _json(channel, "channel")
    )


def reflection(phases, channel: Optional[Mapping[str, Any]] = None) -> np.ndarray:
    """The diagonal ``beta(w) exp(j w)`` (``(K, M)`` complex) that ``phases``
    (``(K, M)`` radians) become on the IRS hardware of ``channel``: each phase rounded
    to the ``2**bits`` levels, then given the reflection model's amplitude."""
    p = np.atleast_2d(np.asarray(phases, dtype=np.float64))
    return _airis.reflection(np.ascontiguousarray(p), _json(channel, "channel"))


def rate(
    source, irs, users, phases=None, mode: str = "geometric", channel=None, seed: int = 0, city=None, los=None
) -> np.ndarray:
    """Achievable rates ``(K,)`` in bit/s, ``B log2(1 + P |c|^2 / (B sigma^2))``, of
    the cascades source -> IRS -> user, with the given ``phases`` (``(K, M)`` radians)
    or those of ``mode``.

    The hops' line of sight: with ``city`` (an :class:`airis.UavIrsEnv` or
    :class:`airis.City`), each hop is traced through its buildings; else ``los`` gives
    it, a pair ``(source_hops, user_hops)`` of bools or ``(K,)`` bool arrays; with
    neither, both hops are in view. Under the default ``log_distance`` path loss (and
    ``free_space``) a blocked hop has no link, so the rate is 0; under UMi and UMa it
    has the NLoS loss. ``channel`` should then be the city's scenario's
    (``env.config["channel"]``) for the rate the env reports."""
    s, i, u = _rows3(source, irs, users)
    if phases is not None:
        phases = np.ascontiguousarray(np.broadcast_to(np.atleast_2d(np.asarray(phases, dtype=np.float64)), (i.shape[0], np.shape(phases)[-1])))
    if city is not None and los is not None:
        raise ValueError("los: give city or los, not both")
    if city is not None:
        if not hasattr(city, "line_of_sight"):
            raise ValueError(f"city: {type(city).__name__}: must be an airis.UavIrsEnv or airis.City")
        # The env traces each hop from its ground end to the UAV: the same order here.
        los = (city.line_of_sight(s, i), city.line_of_sight(u, i))
    if los is None:
        source_los = user_los = None
    else:
        try:
            g, h = los
        except (TypeError, ValueError):
            raise ValueError("los: must be a pair (source_hops, user_hops) of bools or (K,) bool arrays") from None
        k = i.shape[0]
        source_los = np.broadcast_to(np.asarray(g, dtype=bool), (k,)).tolist()
        user_los = np.broadcast_to(np.asarray(h, dtype=bool), (k,)).tolist()
    return _airis.rates_bps(s, i, u, phases, mode, _json(channel, "channel"), int(seed), source_los, user_los)


def propulsion_power(v_h, v_v=0.0, energy: Optional[Mapping[str, Any]] = None) -> np.ndarray:
    """Rotary-wing propulsion power in watts at horizontal speed ``v_h`` and vertical
    speed ``v_v`` (m/s, broadcast), paper Eq. (9) (Zeng et al. 2019)."""
    a, b = np.broadcast_arrays(np.asarray(v_h, dtype=np.float64), np.asarray(v_v, dtype=np.float64))
    shape = a.shape
    out = _airis.propulsion_power(
        np.ascontiguousarray(a.ravel()), np.ascontiguousarray(b.ravel()), _json(energy, "energy")
    )
    return out.reshape(shape)


def default_scenario() -> dict:
    """The paper's single-user scenario, every field of ``UavIrsConfig``, as a dict."""
    return json.loads(_airis.default_config_json())
