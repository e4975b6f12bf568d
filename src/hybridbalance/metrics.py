"""Performance indices on pitch trajectories (Sect. 3.4.2, Tables 2-8, Appendix C).

Works on plain arrays ``(t, theta)`` and knows nothing of how they were made, so
simulated runs and prototype logs share it.

Definitions (written down where the paper is silent)
----------------------------------------------------
* **Tolerance band**: ``tolerance_fraction * |theta_0|`` (5 % of the initial angle;
  Table 6 prints 0.75/1.25/1.75 deg for 15/25/35 deg).
* **Settling time**: the first time after which ``|theta|`` stays inside the band until
  the end of the record. The crossing into the band is located by linear
  interpolation between samples. A record whose last sample is outside the band (or
  that failed) has *not settled*: ``settling_time`` is ``None`` and tables print
  ``not settled``, never NaN.
* **Steady-state window**: the last ``steady_state_fraction`` (10 %) of the simulated
  time, ``t >= t_end - 0.1 (t_end - t_0)`` (Appendix C caption).
* **Steady-state error**: ``|mean(theta)|`` over the window (deg).
* **Steady-state SD**: sample standard deviation (``ddof=1``, MATLAB's ``std``, the
  paper's tool) of ``theta`` over the window (deg).
* **Maximum steady-state deviation**: ``max |theta|`` over the window (deg).
* **Drift rate**: slope of the least-squares line of ``theta`` (deg) against ``t`` (s)
  over the window (deg/s, signed).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from hybridbalance.settings import MetricSettings

__all__ = [
    "PerformanceIndices",
    "MetricSettings",
    "settling_time",
    "steady_state_mask",
    "first_entry_time",
    "performance_indices",
    "five_index_cost",
    "NOT_SETTLED",
]

NOT_SETTLED = "not settled"


@dataclass(frozen=True)
class PerformanceIndices:
    """The paper's indices of one trajectory; angles in degrees."""

    settling_time_s: float | None
    steady_state_error_deg: float
    steady_state_sd_deg: float
    drift_rate_deg_s: float
    max_steady_state_deviation_deg: float
    maximum_angle_deg: float
    tolerance_band_deg: float

    @property
    def settled(self) -> bool:
        return self.settling_time_s is not None

    def as_row(self) -> dict[str, float | str]:
        """Table row: ``settling_time_s`` is the string ``'not settled'`` when unsettled."""
        row: dict[str, float | str] = asdict(self)
        if self.settling_time_s is None:
            row["settling_time_s"] = NOT_SETTLED
        return row


def settling_time(t: np.ndarray, theta: np.ndarray, band: float) -> float | None:
    """First time after which ``|theta| <= band`` holds to the end of the record.

    Returns ``t[0]`` if the record never leaves the band, ``None`` if its last
    sample lies outside it. The entry time is interpolated linearly between the
    last sample outside and the first sample inside.
    """
    t = np.asarray(t, float)
    a = np.abs(np.asarray(theta, float))
    if t.size == 0:
        return None
    outside = np.flatnonzero(a > band)
    if outside.size == 0:
        return float(t[0])
    k = int(outside[-1])
    if k == a.size - 1:
        return None
    # crossing between samples k (outside, a0 > band) and k+1 (inside, a1 <= band): a0 > a1
    a0, a1 = a[k], a[k + 1]
    return float(t[k] + (a0 - band) / (a0 - a1) * (t[k + 1] - t[k]))


def first_entry_time(t: np.ndarray, theta: np.ndarray, band: float) -> float | None:
    """First time ``|theta| <= band``: ``t[0]`` if the record starts in the band, ``None`` if it
    never enters it; interpolated linearly between the last sample outside and the first inside."""
    t = np.asarray(t, float)
    a = np.abs(np.asarray(theta, float))
    inside = np.flatnonzero(a <= band)
    if inside.size == 0:
        return None
    k = int(inside[0])
    if k == 0:
        return float(t[0])
    a0, a1 = a[k - 1], a[k]  # a0 > band >= a1
    return float(t[k - 1] + (a0 - band) / (a0 - a1) * (t[k] - t[k - 1]))


def steady_state_mask(t: np.ndarray, fraction: float) -> np.ndarray:
    """Boolean mask of the trailing ``fraction`` of the time span."""
    t = np.asarray(t, float)
    start = t[-1] - fraction * (t[-1] - t[0])
    return t >= start - 1e-12


def performance_indices(
    t: Sequence[float],
    theta: Sequence[float],
    theta0: float | None = None,
    settings: MetricSettings = MetricSettings(),
    failed: bool = False,
) -> PerformanceIndices:
    """All indices of one pitch record ``theta(t)`` (radians in, degrees out).

    Parameters
    ----------
    t, theta : sequences
        Time (s) and pitch angle (rad).
    theta0 : float, optional
        Initial angle defining the tolerance band (rad); defaults to ``theta[0]``.
    failed : bool
        A failed run (overturned) has no settling time whatever its samples say.
    """
    t = np.asarray(t, float)
    th = np.degrees(np.asarray(theta, float))
    if t.size < 3:
        raise ValueError(f"need at least 3 samples to compute indices, got {t.size}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(th))):
        raise ValueError("time and pitch must be finite")
    if t.shape != th.shape or np.any(np.diff(t) <= 0):
        raise ValueError("time must increase strictly, one pitch sample per time")
    th0 = math.degrees(theta0) if theta0 is not None else th[0]
    band = settings.band_deg(th0)
    rule = settling_time if settings.settling_rule == "last_exit" else first_entry_time
    ts = None if failed else rule(t, th, band)
    mask = steady_state_mask(t, settings.steady_state_fraction)
    tw, thw = t[mask], th[mask]
    if tw.size >= 2:
        sd = float(np.std(thw, ddof=1))
        tc = tw - tw.mean()  # least-squares slope; time increases strictly, so tc @ tc > 0
        slope = float(tc @ thw / (tc @ tc))
    else:
        sd, slope = 0.0, 0.0
    return PerformanceIndices(
        settling_time_s=ts,
        steady_state_error_deg=float(abs(np.mean(thw))),
        steady_state_sd_deg=sd,
        drift_rate_deg_s=slope,
        max_steady_state_deviation_deg=float(np.max(np.abs(thw))),
        maximum_angle_deg=float(np.max(np.abs(th))),
        tolerance_band_deg=float(band),
    )


def _min_max(values: np.ndarray) -> np.ndarray:
    """Eq. 41; a column with no spread normalises to 0 (all candidates equal on it)."""
    lo, hi = np.min(values), np.max(values)
    if hi - lo <= 0:
        return np.zeros_like(values)
    return (values - lo) / (hi - lo)


def five_index_cost(
    settling_times: Iterable[float | None],
    steady_state_errors: Iterable[float],
    steady_state_sds: Iterable[float],
    drift_rates: Iterable[float],
    max_deviations: Iterable[float],
    settings: MetricSettings = MetricSettings(),
) -> np.ndarray:
    """Five-index composite cost ``J5`` of each candidate, Eqs. 41-43.

    Each index is min-max normalised over the candidate set (Eq. 41); drift enters as
    ``|d_r|``, weighted by ``settings.weights``. A candidate that never settled (``None``)
    is given ``settings.unsettled_factor`` times the largest settled time (with that rule
    the paper's Table 2 gives its Table 3 to within 2e-4). If no candidate settled, the
    settling-time column carries no information and normalises to 0.
    """
    ts_list = list(settling_times)
    settled = [v for v in ts_list if v is not None]
    fill = settings.unsettled_factor * max(settled) if settled else 0.0
    ts = np.array([fill if v is None else v for v in ts_list], float)
    cols = [
        ts,
        np.asarray(list(steady_state_errors), float),
        np.asarray(list(steady_state_sds), float),
        np.abs(np.asarray(list(drift_rates), float)),
        np.asarray(list(max_deviations), float),
    ]
    n = ts.size
    if any(c.size != n for c in cols):
        raise ValueError("all index columns must have the same length")
    return sum(w * _min_max(c) for w, c in zip(settings.weights, cols))
