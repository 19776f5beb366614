"""Every input error of a sizing, found before any solve (InputError, exit 2), for either model."""

from __future__ import annotations

from ..architecture import Architecture
from ..constraints import ConstraintSet, check_against_layout
from ..errors import InputError
from ..transient.event import event_from_constraints
from .variables import check_design_keys, resolve_bounds


def check_sizable(architecture: Architecture) -> None:
    """The NLP's critical-speed form needs a disk-like fan (Jp >= Jt), as every turbofan fan is."""
    p = architecture.parameters
    if p.fan_polar_inertia_kg_m2 < p.fan_transverse_inertia_kg_m2:
        raise InputError(architecture.source, "fan.polar_inertia_kg_m2", p.fan_polar_inertia_kg_m2,
                         f"sizer size needs a disk-like fan, Jp >= Jt = {p.fan_transverse_inertia_kg_m2:g} "
                         "(sizer analyze handles slender rotors)")


def check_reduced_inputs(architecture: Architecture, constraints: ConstraintSet) -> None:
    """Every input error of a sizing on the reduced model, raised before any solve (exit 2)."""
    if not architecture.has_reduced_model:
        raise InputError(architecture.source, "rotor", allowed="the reduced (thesis) model describes the two-part "
                         "overhung rotor only ([shaft.a], [shaft.b], two bearings); size this layout with --model fe",
                         has_value=False)
    check_sizable(architecture)
    check_design_keys(architecture.variables("fe"), constraints, architecture.name, _on_rigid_ground(architecture))
    check_against_layout(constraints, architecture)
    resolve_bounds(architecture.variables("reduced"), architecture.design(), constraints)


def check_fe_inputs(architecture, constraints: ConstraintSet) -> None:
    """Every input error of an FE sizing, raised before any solve (exit 2)."""
    _check_fe_set(constraints)
    check_design_keys(architecture.variables("fe"), constraints, architecture.name, _on_rigid_ground(architecture))
    check_against_layout(constraints, architecture)
    _check_params(architecture, constraints, None)
    resolve_bounds(architecture.variables("fe"), architecture.design("fe"), constraints)
    # every optimum is simulated through the set's blade-off event: a bad event is found now
    event_from_constraints(architecture, constraints)
    if architecture.rotor.forward_backward and constraints.transient_limits:
        raise InputError(constraints.source, "transient.limits", allowed=f"not on {architecture.source}'s supports "
                         "given per direction: the transient simulation takes isotropic supports only (sizer size "
                         "--engine rigid sizes the layout on rigid ground; or use a set without [transient.limits])",
                         has_value=False)


def _on_rigid_ground(architecture) -> bool:
    return getattr(architecture, "structure", None) is not None and not getattr(architecture, "coupled", False)


def _check_fe_set(constraints: ConstraintSet) -> None:
    """The FE model has no quasi-static load case; every load row is the redline response."""
    for key, value in constraints.explicit_load_cases.items():
        if value != "dynamic":
            raise InputError(constraints.source, f"load_cases.{key}", value,
                             '"dynamic" with --model fe: the FE rotor has no quasi-static ("static") case; every '
                             "load is its response at the FBO speed (use --model reduced for the thesis's cases)")


def _check_params(architecture, constraints, params):
    crit = constraints.critical_speed
    if "intact_margin" in crit:
        if not any(b.intact_stiffness_N_per_m is not None for b in architecture.rotor.bearings):
            raise InputError(constraints.source, "critical_speed.intact_margin", crit["intact_margin"],
                             f"needs a bearing with an intact-state stiffness in {architecture.name}")
        if architecture.idle_speed_rad_s is None:
            raise InputError(constraints.source, "critical_speed.intact_margin", crit["intact_margin"],
                             f"needs rotor.idle_speed_rad_s in {architecture.source}")


