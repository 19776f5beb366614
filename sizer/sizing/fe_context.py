"""What the FE sizing's rows read: the rotor at a design, its matrices and its responses, as CasADi
symbols inside the NLP, numbers when a design is checked, or stacked arrays for a batch of samples.

One speed point's outputs (``redline_outputs``, each of ``windmill_outputs`` and ``crossing_outputs``)
are a dict with ``bearings``, ``mounts``, ``fan`` and ``tilt`` (:func:`sizer.model.fe.response.point_outputs`):
what a registered quantity's ``point`` expression reads (:mod:`sizer.quantities`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..model.fe import casing_fb
from ..model.fe import response as fe_response
from ..model.fe.casing import fan_relative


@dataclass
class FEContext:
    """What the rows read: the rotor at a design, its matrices, the redline response and the
    tracked forward critical speeds (as fractions of redline), and the solve-time parameters."""

    rotor: Any
    mats: Any
    omega: Any
    q_re: Any
    q_im: Any
    forward: list               # s_j = omega_j / omega_redline, j = 1.. (post-fuse)
    intact: list                # the same for the intact front support
    params: dict                # limit values and other solve-time inputs [SI]
    design: dict
    windmill: list = field(default_factory=list)    # per windmill grid speed: (omega, q_re, q_im)
    forward_modes: list = field(default_factory=list)   # tracked forward modes (physical DOFs)
    crossing: list = field(default_factory=list)    # per crossed critical: (omega, q_re, q_im) there
    damped_mode: Any = None     # (sigma, omega_d) of the damped forward-1 mode at its critical speed
    bearings: dict = field(default_factory=dict)
    mounts: dict = field(default_factory=dict)
    stress: list = field(default_factory=list)

    def __post_init__(self):
        self.bearings = fe_response.bearing_outputs(self.rotor, self.mats, self.omega, self.q_re, self.q_im)
        self.mounts = fe_response.mount_outputs(self.rotor, self.bearings, self.omega, self.q_re, self.q_im)
        self.windmill_outputs = [fe_response.point_outputs(self.rotor, self.mats, *point) for point in self.windmill]
        self.crossing_outputs = [fe_response.point_outputs(self.rotor, self.mats, *point) for point in self.crossing]

    @property
    def redline_outputs(self):
        return {"bearings": self.bearings, "mounts": self.mounts, "fan": self.fan_displacement,
                "tilt": self.fan_tilt}

    def stress_rows(self, torque_factor):
        """Per element end: (segment index, moment^2, von Mises^2 with the design torque)."""
        cache = self.__dict__.setdefault("_stress_cache", {})
        key = id(torque_factor) if not isinstance(torque_factor, float) else torque_factor
        if key in cache:
            return cache[key]
        out = cache[key] = []
        seg_of = self.rotor.element_segments()
        for e, ends in enumerate(fe_response.element_end_forces(self.rotor, self.mats, self.omega, self.q_re,
                                                                self.q_im)):
            s = self.rotor.segments[seg_of[e]]
            torque = self.rotor.lp_shaft_torque_Nm * torque_factor if s.carries_torque else 0.0
            for (_, _, m_re, m_im) in ends:
                m_sq = m_re**2 + m_im**2
                out.append((seg_of[e], m_sq, fe_response.von_mises_squared(m_sq, torque, s.inner_radius_m,
                                                                             s.outer_radius_m)))
        return out

    @property
    def fan_displacement(self):
        """The fan's orbit (relative to the casing on the coupled engine: the rub allowance's measure)."""
        if self.rotor.forward_backward:     # the major semi-axis over a revolution, as (major, 0)
            return casing_fb.fan_orbit(self.rotor, self.mats.fan_dof, self.q_re, self.q_im)
        return fan_relative(self.rotor, self.mats.fan_dof, self.q_re, self.q_im)

    @property
    def fan_tilt(self):
        if self.rotor.forward_backward:
            return casing_fb.fan_tilt(self.rotor, self.mats.fan_dof, self.q_re, self.q_im)
        i = self.mats.fan_dof + 1
        return self.q_re[i], self.q_im[i]
