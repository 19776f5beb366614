"""Engine-layout files (``architectures/*.toml``): the two forms, validation, loading.

A layout file gives the LP rotor (speeds, shaft torque), its shaft, bearings and disks, the
fan (``direct``, ``geometry`` or ``scaled``, see :mod:`sizer.inputs.fan`) and the mount
geometry of fig. 25. Every key carries its SI unit in its name. Two forms, one rotor: the
explicit form is the canonical one (segments, disks and bearings as lists,
:mod:`sizer.inputs.rotor`); the two-part NSA form is a preset that expands into it
(:mod:`sizer.inputs.nsa`) and alone has the reduced model. See README "Layout files".
"""

from __future__ import annotations

import copy
import hashlib
import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

from ._schema import QUANTITY_RANGES, Field, Table, TableList, apply_overrides, collecting_warnings, validate
from ._toml import load_toml
from .design import ENGINE_KINDS, apply_design, derived_geometry, design_of, variables_for
from .errors import InputError, InputWarning, blame_override
from .inputs import nsa
from .inputs.checks import check_bore, check_speeds
from .inputs.coupled import engine_casing
from .inputs.fan import FAN_SCHEMAS, resolve_fan
from .inputs.rotor import EXPLICIT_MOUNTS_SCHEMA, EXPLICIT_ROTOR_SCHEMA, rotor_model
from .inputs.structure import (
    ANISOTROPIC_KEYS,
    STRUCTURE_SCHEMA,
    bearing_coefficients,
    coefficients_for,
    resolve_structure,
)
from .model import RotorParameters
from .model import fan as fan_model
from .model.fe.rotor import RotorModel

__all__ = ["Architecture", "apply_overrides", "architecture_from_dict", "layout_form", "load_architecture"]


def _top_schema(method: str, form: str = "two-part") -> dict:
    """Schema of a layout file: the two-part NSA form or the explicit (canonical) form."""
    common = {
        "name": Field(kind="str", description="layout name used in reports"),
        "description": Field(kind="str", required=False, description="free text"),
        "fan": Table(FAN_SCHEMAS[method]),
        "structure": Table(STRUCTURE_SCHEMA, required=False,
                           description="the engine around the rotor: casing, mounts, pylon (default: rigid ground)"),
    }
    if form == "explicit":
        return {**common, "rotor": Table(EXPLICIT_ROTOR_SCHEMA), "mounts": Table(EXPLICIT_MOUNTS_SCHEMA)}
    scaled = method == "scaled"
    return {
        **common,
        "rotor": Table(nsa.ROTOR_SCHEMA),
        "shaft": Table({"a": Table(nsa._shaft_part_schema()),
                        "b": Table(nsa._shaft_part_schema(radii_required=not scaled))}),
        "bearings": Table(nsa._bearings_schema(required=not scaled), required=not scaled),
        "mounts": Table(nsa.MOUNTS_SCHEMA),
        "mesh": Table(nsa.MESH_SCHEMA, required=False, description="FE mesh of the two-part shaft"),
    }


def layout_form(data: Mapping) -> str:
    """"explicit" when the rotor is given as [[rotor.segment]] tables, else "two-part"."""
    rotor = data.get("rotor") if isinstance(data, Mapping) else None
    return "explicit" if isinstance(rotor, Mapping) and "segment" in rotor else "two-part"


@dataclass(frozen=True)
class Architecture:
    """A validated engine layout.

    Attributes
    ----------
    name : layout name
    source : file it came from ("<dict>" when built in memory)
    sha256 : of the file's bytes ("" when built in memory)
    data : the validated input tree (defaults filled in)
    fan : resolved fan mass properties
    rotor : the rotor as the FE model sees it (segments, disks, bearings, mounts)
    parameters : the flat SI parameter set of the reduced (thesis) model, or None when the
        layout is not the two-part overhung rotor the closed form describes
    form : "two-part" (the thesis's NSA form, a preset) or "explicit" (the canonical
        [[rotor.segment]], [[rotor.disk]] and [[rotor.bearing]] lists)
    overrides : (dotted key, value) pairs applied on top of the file (``--set``)
    canonical : the rotor in the canonical form, ``{"rotor": ..., "mounts": ...}`` (validated;
        the two-part form expanded, :func:`sizer.inputs.nsa.expand`): what ``rotor`` is built from
    file_keys : canonical key -> the file's key for the two-part form (None: the same keys)
    """

    name: str
    source: str
    sha256: str
    data: Mapping[str, Any]
    fan: fan_model.FanMassProperties
    parameters: RotorParameters | None
    rotor: RotorModel = None
    description: str = ""
    raw: Mapping[str, Any] | None = None   # the parsed file before validation (what-if re-validates it)
    form: str = "two-part"
    length_variables: Mapping[str, str] = field(default_factory=dict)
    overrides: tuple = ()
    canonical: Mapping[str, Any] | None = field(default=None, compare=False, repr=False)
    file_keys: Mapping[str, str] | None = field(default=None, compare=False, repr=False)
    #: the engine around the rotor (``[structure]``, :mod:`sizer.inputs.structure`), None for rigid ground
    structure: Any = field(default=None, compare=False, repr=False)
    #: bearing name -> Coefficients of the bearings given per direction (kxx, kyy, ...)
    bearing_coefficients: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)
    #: values allowed but unlikely to be meant (:class:`~sizer.errors.InputWarning`), found while
    #: validating; the command line prints them
    warnings: tuple = field(default=(), compare=False, repr=False)

    @property
    def fan_method(self) -> str:
        return self.data["fan"]["method"]

    @property
    def has_reduced_model(self) -> bool:
        """The thesis model stands the rotor on rigid ground: a layout on its casing has none."""
        return self.parameters is not None and not self.coupled

    @property
    def idle_speed_rad_s(self) -> float | None:
        return self.data["rotor"].get("idle_speed_rad_s")

    @property
    def windmill_band_rad_s(self) -> tuple | None:
        band = self.data["rotor"].get("windmill_band_rad_s")
        return tuple(band) if band else None

    @property
    def windmill_speed_rad_s(self) -> float | None:
        return self.data["rotor"].get("windmill_speed_rad_s")

    def variables(self, model: str = "fe") -> tuple:
        """The design variables of this layout (``reduced``: the seven of the thesis model)."""
        allv = variables_for(self.rotor, dict(self.length_variables))
        if model == "reduced":
            return tuple(v for v in allv if v.kind not in ("damping", *ENGINE_KINDS))
        return allv

    @property
    def coupled(self) -> bool:
        """Whether the rotor stands on the engine's casing and mounts (:meth:`on_structure`)."""
        return self.rotor is not None and self.rotor.casing is not None

    def on_structure(self) -> "Architecture":
        """This layout with its rotor on the ``[structure]``'s casing and mounts in the complex form
        that the sizing NLP writes (:mod:`sizer.inputs.coupled`); raises ValueError (``NotIsotropic``)
        naming the part of the structure that needs the real-coordinate model, or when the layout
        has no ``[structure]``."""
        if self.structure is None:
            raise ValueError(f"{self.source}: no [structure] table: the rotor stands on rigid ground")
        casing = engine_casing(self.structure, dict(self.bearing_coefficients))
        return replace(self, rotor=replace(self.rotor, casing=casing))

    def on_rigid_ground(self) -> "Architecture":
        """This layout with its rotor on rigid ground (the free-body mount loads), as sized before
        the coupled engine; itself when it already is."""
        if not self.coupled:
            return self
        return replace(self, rotor=replace(self.rotor, casing=None))

    def design(self, model: str = "reduced", rotor=None) -> dict:
        """The layout's values of the design variables plus every inner radius [SI]; those of
        ``rotor`` (this layout's rotor with another design applied) if given."""
        rotor = self.rotor if rotor is None else rotor
        values = {k: float(v) for k, v in design_of(rotor, self.variables(model)).items()}
        values.update({k: float(v) for k, v in derived_geometry(rotor).items()})
        return values

    def file_key(self, key: str) -> str | None:
        """The file's key of a canonical key (``rotor.bearing[1].stiffness_N_per_m`` is
        ``bearings.front_stiffness_N_per_m`` in the two-part form), None where the file has none."""
        return key if self.file_keys is None else self.file_keys.get(key)

    def design_tree(self, design: dict | None = None) -> dict:
        """The validated tree (``data``) with ``design`` (design-variable values, SI; others ignored)
        written in where the file keeps each value: every segment's radii and length (and, in the
        explicit form, its element count, which would otherwise follow the length), every bearing's
        stiffness and damper."""
        tree = copy.deepcopy(dict(self.data))
        variables = self.variables("fe")
        names = {v.name for v in variables}
        rotor = apply_design(self.rotor, variables, {k: float(v) for k, v in (design or {}).items() if k in names})
        leaves = {}
        for i, s in enumerate(rotor.segments):
            leaves.update({f"rotor.segment[{i}].outer_radius_m": float(s.outer_radius_m),
                           f"rotor.segment[{i}].inner_radius_m": float(s.inner_radius_m),
                           f"rotor.segment[{i}].length_m": float(s.length_m),
                           f"rotor.segment[{i}].elements": int(s.elements)})
        per_direction = coefficients_for(rotor, self.bearing_coefficients)
        for j, b in enumerate(rotor.bearings):
            if b.name in per_direction:     # given per direction: scaled to the design's mean (structure.with_mean)
                c = per_direction[b.name]
                leaves.update({f"rotor.bearing[{j}].{k}": float(getattr(c, k)) for k in ANISOTROPIC_KEYS})
                continue
            leaves.update({f"rotor.bearing[{j}].stiffness_N_per_m": float(b.stiffness_N_per_m),
                           f"rotor.bearing[{j}].damping_Ns_per_m": float(b.damping_Ns_per_m)})
        for key, value in leaves.items():
            target = self.file_key(key)
            if target is not None:
                _set_leaf(tree, target, value)
        if rotor.casing is not None:        # the structure's keys are the file's own, in the file's form
            structure = tree.get("structure", {})

            def form(table: dict, direct: str, x: str, y: str, k, k_y) -> tuple:
                # a support given per direction (kxx, kyy) stays so even where the two are equal
                if x in table:
                    return (x, k), (y, k if k_y is None else k_y)
                return ((direct, k),)

            for m in rotor.casing.mounts:
                table = structure.get("mount", {}).get(m.name, {})
                for key, value in form(table, "stiffness_N_per_m", "kxx", "kyy", m.stiffness_N_per_m,
                                       m.stiffness_y_N_per_m):
                    _set_leaf(tree, f"structure.mount.{m.name}.{key}", float(value))
            for h in rotor.casing.housings:
                table = structure.get("bearing", {}).get(h.bearing, {})
                for key, value in form(table, "housing_stiffness_N_per_m", "housing_kxx", "housing_kyy",
                                       h.stiffness_N_per_m, h.stiffness_y_N_per_m):
                    _set_leaf(tree, f"structure.bearing.{h.bearing}.{key}", float(value))
        return tree

    def _leaves(self):
        """Every input leaf as (dotted key, value, its schema Field or None), in file order."""
        def walk(node, spec, prefix):
            for key, value in node.items():
                sub = spec.get(key) if isinstance(spec, Mapping) else None
                if isinstance(value, dict):
                    yield from walk(value, sub.fields if isinstance(sub, Table) else {}, f"{prefix}{key}.")
                elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
                    fields_ = sub.fields if isinstance(sub, TableList) else {}
                    for i, item in enumerate(value):
                        yield from walk(item, fields_, f"{prefix}{key}[{i}].")
                else:
                    yield f"{prefix}{key}", value, sub if isinstance(sub, Field) else None

        yield from walk(self.data, _top_schema(self.fan_method, self.form), "")

    def extreme_inputs(self, count: int = 3) -> list[tuple[str, float, str]]:
        """The inputs nearest an end of their quantity class's physical range, as
        (dotted key, value, "near the top|bottom of <what>'s range"), nearest first: the
        likely cause when the model gives a non-finite result."""
        scored = []
        for key, value, field_ in self._leaves():
            if field_ is None or not field_.quantity or not isinstance(value, (int, float)) \
                    or isinstance(value, bool):
                continue
            lo, hi = field_.physical_range()
            if lo <= 0 or value <= 0 or field_.kind != "float":
                continue
            width = math.log10(hi / lo)
            low, high = math.log10(value / lo) / width, math.log10(hi / value) / width
            what = QUANTITY_RANGES[field_.quantity][3]
            scored.append((min(low, high), key, float(value),
                           f"near the {'bottom' if low < high else 'top'} of the range of {what}"))
        scored.sort()
        return [(k, v, why) for score, k, v, why in scored[:count] if score < 0.1]

    def inputs_table(self) -> list[tuple[str, Any, str]]:
        """Every input as (dotted key, value, unit) for reports."""
        return [(key, value, field_.unit if field_ is not None else "") for key, value, field_ in self._leaves()]


_INDEX = re.compile(r"^(\w+)\[(\d+)\]$")


def _set_leaf(tree: dict, dotted: str, value) -> None:
    """Set ``rotor.segment[2].length_m``-style ``dotted`` in ``tree`` (tables created as needed)."""
    node = tree
    parts = dotted.split(".")
    for part in parts[:-1]:
        m = _INDEX.match(part)
        node = node[m.group(1)][int(m.group(2))] if m else node.setdefault(part, {})
    node[parts[-1]] = value


def architecture_from_dict(data: Mapping, source: str = "<dict>", sha256: str = "", overrides=(),
                           validated: bool = False) -> Architecture:
    """Validate a layout tree (as parsed from TOML) and resolve the fan, the FE rotor and,
    for the two-part form, the parameters of the reduced (thesis) model.

    validated : ``data`` is an already validated tree (``Architecture.data``), possibly with
        numpy arrays in its numeric leaves (a batch of samples, see :mod:`sizer.uncertainty`);
        the schema is not applied again, the cross-checks between keys are (on every sample)

    The result's ``warnings`` hold the values outside their typical range and a front support
    softer intact than after its fuse (none for an already validated tree).
    """
    if validated:
        return _architecture_from_dict(data, source, sha256, overrides, validated)
    with collecting_warnings() as found:
        arch = _architecture_from_dict(data, source, sha256, overrides, validated)
    return replace(arch, warnings=tuple(found) + _support_warnings(arch))


def _support_warnings(arch: Architecture) -> tuple:
    """A fused support whose intact stiffness is below its post-fuse one: allowed, but the fuse
    is there to soften the support, so the two are more likely swapped than meant."""
    out = []
    for i, b in enumerate(arch.rotor.bearings):
        if b.intact_stiffness_N_per_m is None or not b.intact_stiffness_N_per_m < b.stiffness_N_per_m:
            continue
        intact = arch.file_key(f"rotor.bearing[{i}].intact_stiffness_N_per_m")
        after = arch.file_key(f"rotor.bearing[{i}].stiffness_N_per_m")
        out.append(InputWarning(arch.source, intact, b.intact_stiffness_N_per_m, f"softer than the post-fuse "
                                f"{after} = {b.stiffness_N_per_m:g} N/m: an intact support is the stiffer one (its "
                                "fuse drops the stiffness 2-10 times); are the two swapped? Used as given "
                                "(--no-warnings hides this)"))
    return tuple(out)


def _fan_method(source, data) -> str:
    """The [fan] table's method, or an InputError naming what is missing or wrong."""
    if not isinstance(data, Mapping):
        raise InputError(source, allowed="expected a TOML table at the top level")
    fan_raw = data.get("fan")
    method = fan_raw.get("method") if isinstance(fan_raw, Mapping) else None
    if isinstance(method, str) and method in FAN_SCHEMAS:
        return method
    if "fan" in data and not isinstance(fan_raw, Mapping):
        raise InputError(source, "fan", fan_raw, "a table: [fan]")
    if not isinstance(fan_raw, Mapping):
        raise InputError(source, "fan", allowed="missing; required: a [fan] table", has_value=False)
    if "method" not in fan_raw:
        raise InputError(source, "fan.method", allowed='missing; required: one of "direct", "geometry", '
                         '"scaled"', has_value=False)
    raise InputError(source, "fan.method", method, 'one of "direct", "geometry", "scaled"')


def _architecture_from_dict(data: Mapping, source, sha256, overrides, validated) -> Architecture:
    method = _fan_method(source, data)
    form = layout_form(data)
    if form == "explicit" and method == "scaled":
        raise InputError(source, "fan.method", method, 'the "scaled" method scales part B from part A (eq. 108) '
                         'and needs the two-part [shaft.a]/[shaft.b] form; use "direct" or "geometry"')
    tree = copy.deepcopy(dict(data)) if validated else validate(source, data, _top_schema(method, form))
    check_speeds(source, tree["rotor"], overrides)
    fan_props, scaled = resolve_fan(source, tree, overrides)
    params, file_keys, station_names = None, None, None
    if form == "explicit":
        canonical = {"rotor": tree["rotor"], "mounts": tree["mounts"]}
    else:
        if scaled is not None:      # eq. 108 and eq. 110 supply what the file leaves out
            nsa.fill_scaled(source, tree, scaled)
        for part in ("a", "b"):
            check_bore(source, f"shaft.{part}.", tree["shaft"][part], overrides)
        nsa.check_bearings(source, tree)
        params = nsa.reduced_parameters(tree, fan_props)
        canonical, file_keys = nsa.expand(tree)
        station_names = nsa.STATION_NAMES
    rotor, length_variables = rotor_model(source, canonical, fan_props, overrides, station_names,
                                          check_mounts=form == "explicit")
    structure = resolve_structure(source, tree, canonical, rotor) if "structure" in tree else None
    return Architecture(name=tree["name"], source=str(source), sha256=sha256, data=tree, fan=fan_props,
                        parameters=params, rotor=rotor, description=tree.get("description", ""),
                        raw=copy.deepcopy(dict(data)), form=form, length_variables=length_variables,
                        overrides=tuple(overrides), canonical=canonical, file_keys=file_keys, structure=structure,
                        bearing_coefficients=bearing_coefficients(source, canonical))


def load_architecture(path, overrides: Mapping[str, Any] | None = None) -> Architecture:
    """Load and validate a layout file; ``overrides`` maps dotted keys to new values.

    Raises
    ------
    InputError : for any mistake in the file or an override (names file, key, value)
    """
    path = Path(path)
    data = load_toml(path)
    sha = hashlib.sha256(path.read_bytes()).hexdigest()
    if overrides:
        data = apply_overrides(data, overrides, f"--set (for {path})")
    try:
        arch = architecture_from_dict(data, source=str(path), sha256=sha, overrides=tuple((overrides or {}).items()))
    except InputError as exc:
        raise blame_override(exc, path, overrides) from None
    if overrides and arch.warnings:
        arch = replace(arch, warnings=tuple(blame_override(w, path, overrides) for w in arch.warnings))
    return arch

