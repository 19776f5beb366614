"""What happens at a blade-off, in time: the speed profile and the event's parameters.

1. balanced running at redline (the rotor centred, at rest in its whirl coordinates);
2. at t = 0 the blade leaves: the unbalance m eps rises from 0 to its full value, in a step or
   over ``release_time_s`` (a smooth ramp);
3. the front-bearing fuse breaks when its load passes the layout's fuse rating: the support
   stiffness drops from the intact to the post-fuse value;
4. the speed runs down from redline to the windmill speed: an exponential with a time
   constant, Omega(t) = Omega_w + (Omega_0 - Omega_w) exp(-t / tau), or a table (t, Omega);
5. windmilling goes on at the windmill speed.

The constraint file's ``[transient]`` table sets these; without one, the defaults below.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from .._schema import Field, check_value
from ..constraints import check_against_layout
from ..errors import InputError

#: run-down time constant when nothing is given: the fan of a high-bypass engine loses most of
#: its speed within 10-15 s of the shutdown that follows the release (CS-E 810's 15 s);
#: tau = 3 s takes it 95 % of the way in 9 s
DEFAULT_TIME_CONSTANT_S = 3.0
#: the windmill speed as a fraction of redline when neither the set nor the layout gives one:
#: about 25 % N1 (Walsh & Fletcher: 20 % at Mach 0.4, 33 % at Mach 0.8)
DEFAULT_WINDMILL_FRACTION = 0.25
DEFAULT_DURATION_S = 15.0


@dataclass(frozen=True)
class SpeedProfile:
    """Spin speed against time: an exponential run-down or a table (linear between points).

    kind : "constant" | "exponential" | "table"
    """

    kind: str
    initial_rad_s: float
    final_rad_s: float
    time_constant_s: float = DEFAULT_TIME_CONSTANT_S
    table_t_s: tuple = ()
    table_speed_rad_s: tuple = ()

    def speed(self, t):
        t = np.asarray(t, dtype=float)
        if self.kind == "constant":
            return np.full_like(t, self.initial_rad_s)
        if self.kind == "exponential":
            return self.final_rad_s + (self.initial_rad_s - self.final_rad_s) * np.exp(-t / self.time_constant_s)
        return np.interp(t, self.table_t_s, self.table_speed_rad_s)

    def acceleration(self, t):
        t = np.asarray(t, dtype=float)
        if self.kind == "constant":
            return np.zeros_like(t)
        if self.kind == "exponential":
            return -(self.initial_rad_s - self.final_rad_s) / self.time_constant_s * np.exp(-t / self.time_constant_s)
        slopes = np.diff(self.table_speed_rad_s) / np.diff(self.table_t_s)
        idx = np.clip(np.searchsorted(self.table_t_s, t, side="right") - 1, 0, len(slopes) - 1)
        out = slopes[idx]
        return np.where(t >= self.table_t_s[-1], 0.0, out)

    def theta(self, t):
        """Rotor angle theta(t) = integral of Omega from 0 [rad] (exact for each kind)."""
        t = np.asarray(t, dtype=float)
        if self.kind == "constant":
            return self.initial_rad_s * t
        if self.kind == "exponential":
            w0, wf, tau = self.initial_rad_s, self.final_rad_s, self.time_constant_s
            return wf * t + (w0 - wf) * tau * (1 - np.exp(-t / tau))
        tt, ww = np.asarray(self.table_t_s), np.asarray(self.table_speed_rad_s)
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (ww[1:] + ww[:-1]) * np.diff(tt))])
        k = np.clip(np.searchsorted(tt, t, side="right") - 1, 0, len(tt) - 1)
        dt = t - tt[k]
        slope = np.where(k < len(tt) - 1, (ww[np.minimum(k + 1, len(tt) - 1)] - ww[k]) /
                         np.where(k < len(tt) - 1, tt[np.minimum(k + 1, len(tt) - 1)] - tt[k], 1.0), 0.0)
        return cum[k] + ww[k] * dt + 0.5 * slope * dt**2

    def casadi(self, t, theta_state=None):
        """(Omega, dOmega/dt, theta) as CasADi expressions of time t (the table form takes
        theta from the ODE state ``theta_state``)."""
        if self.kind == "constant":
            return self.initial_rad_s + 0 * t, 0 * t, self.initial_rad_s * t
        if self.kind == "exponential":
            w0, wf, tau = self.initial_rad_s, self.final_rad_s, self.time_constant_s
            e = ca.exp(-t / tau)
            return wf + (w0 - wf) * e, -(w0 - wf) / tau * e, wf * t + (w0 - wf) * tau * (1 - e)
        tt = list(self.table_t_s) + [self.table_t_s[-1] + 1e6]
        ww = list(self.table_speed_rad_s) + [self.table_speed_rad_s[-1]]
        omega = ca.interpolant("omega_table", "linear", [tt], ww)(t)
        slopes = list(np.diff(ww) / np.diff(tt)) + [0.0]
        # the slope is piecewise constant: a zero-order hold on the table's intervals
        mids = [tt[0]] + [0.5 * (a + b) for a, b in zip(tt[:-1], tt[1:])]
        hold = ca.interpolant("domega_table", "linear", [mids + [mids[-1] + 1.0]], slopes + [0.0])
        return omega, hold(t), theta_state


@dataclass(frozen=True)
class TransientEvent:
    """The parameters of one simulated blade-off event (SI)."""

    profile: SpeedProfile
    duration_s: float = DEFAULT_DURATION_S
    release_time_s: float = 0.0
    fuse: bool = True            # start intact and break at the fuse load (if the layout gives both)
    limits: dict = field(default_factory=dict)   # [transient.limits]: peak limits by key

    @property
    def constant_speed(self) -> bool:
        return self.profile.kind == "constant"


def speed_table_path(constraints) -> Path | None:
    """The run-down table a set's [transient] names (relative to the set's file), or None."""
    if constraints is None or "speed_table" not in constraints.data.get("transient", {}):
        return None
    base = Path(constraints.source.split(" (with --set")[0]).parent
    return base / constraints.data["transient"]["speed_table"]


TRANSIENT_KEYS = ("windmill_speed_rad_s", "rundown_time_constant_s", "speed_table", "release_time_s", "duration_s")


#: the columns of a run-down table, in order (a header line, if any, names them)
TABLE_COLUMNS = ("time_s", "speed_rad_s")
#: how far a table's first speed may be from redline, and its speeds above it: a table typed to
#: four significant digits (448.9 for 448.9336 rad/s) is the same event
REDLINE_TOLERANCE = 1e-3


def _cell(where, line, column, text, spec):
    """One cell of the table as a number checked against ``spec`` (InputError naming the line and
    the column)."""
    try:
        value = float(text)
    except ValueError:
        raise InputError(where, f"line {line}, {column}", text, spec.allowed()) from None
    return check_value(where, f"line {line}, {column}", value, spec)


def _read_table(constraints, path: Path, architecture):
    """(times, speeds) of a run-down table: every cell within the physical range of its column,
    times increasing from 0, the first speed at redline and none above it."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(constraints.source, "transient.speed_table", constraints.data["transient"]["speed_table"],
                         f"cannot be read ({exc.strerror}): {path}") from None
    where = f"{path} (transient.speed_table of {constraints.source})"
    try:
        text = raw.decode("utf-8-sig")        # a byte-order mark, as some editors write, is not an error
    except UnicodeDecodeError:
        raise InputError(where, allowed="is not UTF-8 text; expected a CSV of time_s, speed_rad_s "
                         "(save it as UTF-8)") from None
    redline = float(architecture.rotor.operating_speed_rad_s)
    speed = Field(unit="rad/s", positive=True, quantity="speed")
    time = Field(unit="s", positive=True, quantity="time")
    t, w = [], []
    header_allowed = True
    for k, row in enumerate(csv.reader(text.splitlines())):
        line = k + 1
        cells = [c.strip() for c in row]
        if not any(cells) or cells[0].startswith("#"):
            continue
        if header_allowed:
            header_allowed = False
            try:
                float(cells[0])
            except ValueError:
                if tuple(cells) != TABLE_COLUMNS:
                    raise InputError(where, f"line {line}", ", ".join(cells), "a header names the columns "
                                     "time_s, speed_rad_s in this order (or leave it out)") from None
                continue
        if len(cells) != 2:
            raise InputError(where, f"line {line}", ", ".join(cells), "expected two numbers: time_s, speed_rad_s")
        if not t:
            value = _cell(where, line, "time_s", cells[0], Field(unit="s", nonnegative=True))
            if value != 0.0:
                raise InputError(where, f"line {line}, time_s", value, "0: the table starts at the release")
        else:
            value = _cell(where, line, "time_s", cells[0], time)
            if not value > t[-1]:
                raise InputError(where, f"line {line}, time_s", value, f"greater than the previous row's "
                                 f"{t[-1]:g} s: times increasing from 0")
        t.append(value)
        value = _cell(where, line, "speed_rad_s", cells[1], speed)
        at_redline = f"rotor.operating_speed_rad_s = {redline:g} rad/s in {architecture.source}"
        if len(w) == 0 and abs(value - redline) > REDLINE_TOLERANCE * redline:
            raise InputError(where, f"line {line}, speed_rad_s", value, f"redline ({at_redline}, within "
                             f"{100 * REDLINE_TOLERANCE:g} %): the run-down starts where the blade leaves")
        if value > redline * (1 + REDLINE_TOLERANCE):
            raise InputError(where, f"line {line}, speed_rad_s", value, f"at most redline ({at_redline}): a "
                             "run-down, not a run-up")
        w.append(value)
    if len(t) < 2:
        raise InputError(where, allowed="at least two rows of time_s, speed_rad_s; times increasing from 0, "
                         "the first speed at redline")
    return tuple(t), tuple(w)


def event_from_constraints(architecture, constraints=None, constant_speed: bool = False,
                           duration_s: float | None = None) -> TransientEvent:
    """The event for a layout from a constraint set's ``[transient]`` (or the defaults)."""
    if constraints is not None:     # a peak limit on a bearing the layout lacks would go unchecked
        check_against_layout(constraints, architecture)
    redline = float(architecture.rotor.operating_speed_rad_s)
    data = dict(constraints.data.get("transient", {})) if constraints is not None else {}
    limits = dict(data.pop("limits", {}))
    windmill = data.get("windmill_speed_rad_s") or getattr(architecture, "windmill_speed_rad_s", None) \
        or DEFAULT_WINDMILL_FRACTION * redline
    duration = float(duration_s if duration_s is not None else data.get("duration_s", DEFAULT_DURATION_S))
    if constant_speed:
        profile = SpeedProfile("constant", redline, redline)
        return TransientEvent(profile, duration, float(data.get("release_time_s", 0.0)), fuse=False, limits=limits)
    if "speed_table" in data:
        for key in ("windmill_speed_rad_s", "rundown_time_constant_s"):
            if key in data:
                raise constraints.input_error(f"transient.{key}", data[key], "not with transient.speed_table: the "
                                              "table is the whole run-down (its last speed is the windmill speed); "
                                              "give one or the other")
        t, w = _read_table(constraints, speed_table_path(constraints), architecture)
        profile = SpeedProfile("table", w[0], w[-1], table_t_s=t, table_speed_rad_s=w)
    else:
        tau = float(data.get("rundown_time_constant_s", DEFAULT_TIME_CONSTANT_S))
        profile = SpeedProfile("exponential", redline, float(windmill), tau)
    return TransientEvent(profile, duration, float(data.get("release_time_s", 0.0)), fuse=True, limits=limits)
