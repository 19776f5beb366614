"""Where things sit along the rotor: a station-tied axial position (:class:`Point`) and the casing
free body's mount layout (:class:`MountLayout`), used by :mod:`.rotor` and the engine casing."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Point:
    """An axial position tied to a station: z = z(station) + offset_m."""

    station: int
    offset_m: Any = 0.0


@dataclass(frozen=True)
class MountLayout:
    """The casing free body (thesis fig. 25, generalised to station-tied positions).

    Two engine mounts (front and rear) carry the bearing forces, the weight at the
    engine centre of gravity and the thrust-link load, which acts at ``thrust_point``
    at ``thrust_angle_rad`` with the thrust line ``thrust_offset_m`` (L7) from it.
    """

    front: Point
    rear: Point
    centre_of_gravity: Point
    thrust_point: Point
    thrust_offset_m: Any
    thrust_angle_rad: Any
    net_thrust_N: Any
    engine_mass_kg: Any
    gravity_m_per_s2: Any
