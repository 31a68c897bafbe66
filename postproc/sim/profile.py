"""Machine profiles: the controller facts the motion model needs.

A profile is a frozen dataclass loaded from TOML (built-in names live in
``postproc/sim/profiles/*.toml``; ``--machine FILE`` loads any file) with
``--machine-set key=value`` overrides (:func:`postproc.sim.profiles.load_profile`).
Units are in the key names.  :data:`FIELD_RULES` states what each key accepts;
:func:`check_profile` enforces it (RP602 on an impossible value).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace


def transition_names() -> tuple[str, ...]:
    """What ``transition`` accepts: the registered corner models (``repost.corner_models.v1``)."""
    from .corner_models import model_names

    return model_names()


KINEMATICS_XYZ = "xyz"                         # no rotary axes (the default)


@dataclass(frozen=True)
class KinematicsProfile:
    """The ``[kinematics]`` table: the machine family and where its axes are (docs/kinematics.md).

    Lengths in mm from program zero (``*_rot_point``: the C axis centre) or from
    the C centre (``*_offset``: the tilting axis centre); limits ``()`` = unlimited.
    """

    type: str = KINEMATICS_XYZ                 # "xyz" | "xyzac-trt" | "xyzbc-trt" | a plugin
    x_rot_point: float = 0.0
    y_rot_point: float = 0.0
    z_rot_point: float = 0.0
    x_offset: float = 0.0                      # xyzbc-trt: B axis centre from the C centre, X
    y_offset: float = 0.0                      # xyzac-trt: A axis centre from the C centre, Y
    z_offset: float = 0.0                      # tilting axis centre from the C centre, Z
    conventional_directions: bool = False      # True: ISO 841 (LinuxCNC con = +1)
    a_limits_deg: tuple[float, ...] = ()
    b_limits_deg: tuple[float, ...] = ()
    c_limits_deg: tuple[float, ...] = ()
    rtcp: bool = False                         # controller does tool-centre-point control
    retract_mm: float = 20.0                   # retract along the tool axis for a rotary flip

    @property
    def has_rotary(self) -> bool:
        return self.type != KINEMATICS_XYZ


#: [kinematics] key -> rule (the kinds of FIELD_RULES plus "limits": [] or [min, max])
KINEMATICS_RULES: dict[str, tuple] = {
    "type": ("name",),
    **{k: ("float", -1e6, 1e6, True) for k in ("x_rot_point", "y_rot_point", "z_rot_point",
                                                "x_offset", "y_offset", "z_offset")},
    "conventional_directions": ("bool",),
    "a_limits_deg": ("limits",), "b_limits_deg": ("limits",), "c_limits_deg": ("limits",),
    "rtcp": ("bool",),
    "retract_mm": ("float", 0.0, 1e4, False),
}
KINEMATICS_KEYS = tuple(f.name for f in fields(KinematicsProfile))
assert set(KINEMATICS_KEYS) == set(KINEMATICS_RULES), "KINEMATICS_RULES out of sync"
VELOCITY_PROFILES = ("scurve", "trapezoid")
PLANNERS = ("generic", "linuxcnc")


@dataclass(frozen=True)
class MachineProfile:
    """Controller description (see docs/motion-model.md for every key)."""

    name: str = "custom"
    description: str = ""
    interpolation_period_s: float = 0.002      # T: interpolation / servo period
    max_feed_mm_min: float = 10000.0           # F_max for feed moves
    rapid_feed_mm_min: float = 20000.0         # G0 traverse speed
    max_accel_mm_s2: float = 1000.0            # tangential acceleration limit
    max_jerk_mm_s3: float = 20000.0            # tangential jerk limit (S-curve)
    corner_accel_mm_s2: float = 1000.0         # A of the corner (normal) acceleration limit
    transition: str = "arc"                    # a corner model: direct | line | arc | spline | ...
    corner_tolerance_mm: float = 0.01          # eps: allowed corner-blend deviation
    lookahead_blocks: int = 100                # planner window
    min_block_time_s: float = 0.001            # block processing time
    blend_fraction: float = 0.5                # share of each neighbour a blend may use
    blend_accel_fraction: float = 1.0          # share of max accel along arcs and blend arcs
    axis_max_accel_mm_s2: tuple[float, float, float] | None = None
    servo_kv_1_s: float | None = None          # position loop gain Kv (1/s); None: no servo model
    servo_feedforward: float = 0.0             # velocity feed-forward fraction (0..1)
    assumptions: str = ""                      # which values are assumed, not documented
    # --- added by the motion model (issue 4) ---
    velocity_profile: str = "scurve"           # scurve (7-phase, jerk-limited) | trapezoid
    planner: str = "generic"                   # generic | linuxcnc (tp.c corner rules)
    arc_normal_accel_fraction: float = 1.0     # share of corner_accel for v <= sqrt(a R) on arcs
    kink_ratio: float = 0.0                    # LinuxCNC ARC_BLEND_KINK_RATIO (0: off)
    stop_overhead_s: float = 0.0               # dead time added at every exact stop
    lookahead_counts_blends: bool = False      # a blend arc is a planner segment of its own
    min_corner_angle_deg: float = 0.0          # joints turning less than this are free (alpha = 0)
    blend_overhead_s: float = 0.0              # time added per blended corner (calibrated, LinuxCNC)
    blend_overhead_exponent: float = 1.5       # weight (1 - v_corner / F) ** exponent
    naivecam: bool = False                     # merge collinear G1 chains (LinuxCNC canon, G64 Q = P)
    kink_half_accel: bool = False              # LinuxCNC: half acceleration next to tangent kinks
    kinematics: KinematicsProfile = KinematicsProfile()   # [kinematics] table (issue 13)

    @property
    def period_s(self) -> float:
        return self.interpolation_period_s

    @property
    def max_feed_mm_s(self) -> float:
        return self.max_feed_mm_min / 60.0

    @property
    def rapid_mm_s(self) -> float:
        return self.rapid_feed_mm_min / 60.0

    @property
    def has_servo(self) -> bool:
        return self.servo_kv_1_s is not None


#: key -> (kind, minimum, maximum, min_inclusive); kind: float|int|str|bool|axes|optfloat
FIELD_RULES: dict[str, tuple] = {
    "name": ("str",), "description": ("str",), "assumptions": ("str",),
    "interpolation_period_s": ("float", 1e-5, 0.1, False),
    "max_feed_mm_min": ("float", 0.0, 1e6, False),
    "rapid_feed_mm_min": ("float", 0.0, 1e6, False),
    "max_accel_mm_s2": ("float", 0.0, 1e6, False),
    "max_jerk_mm_s3": ("float", 0.0, 1e9, False),
    "corner_accel_mm_s2": ("float", 0.0, 1e6, False),
    "transition": ("choice", transition_names),
    "corner_tolerance_mm": ("float", 0.0, 10.0, True),
    "lookahead_blocks": ("int", 1, 1_000_000, True),
    "min_block_time_s": ("float", 0.0, 1.0, True),
    "blend_fraction": ("float", 0.0, 0.5, False),
    "blend_accel_fraction": ("float", 0.0, 1.0, False),
    "axis_max_accel_mm_s2": ("axes", 0.0, 1e6, False),
    "servo_kv_1_s": ("optfloat", 0.0, 1e4, False),
    "servo_feedforward": ("float", 0.0, 1.0, True),
    "velocity_profile": ("choice", VELOCITY_PROFILES),
    "planner": ("choice", PLANNERS),
    "arc_normal_accel_fraction": ("float", 0.0, 1.0, False),
    "kink_ratio": ("float", 0.0, 1.0, True),
    "stop_overhead_s": ("float", 0.0, 10.0, True),
    "lookahead_counts_blends": ("bool",),
    "min_corner_angle_deg": ("float", 0.0, 10.0, True),
    "blend_overhead_s": ("float", 0.0, 1.0, True),
    "blend_overhead_exponent": ("float", 0.0, 10.0, True),
    "naivecam": ("bool",),
    "kink_half_accel": ("bool",),
    "kinematics": ("table",),
}

FIELD_NAMES = tuple(f.name for f in fields(MachineProfile))
assert set(FIELD_NAMES) == set(FIELD_RULES), "FIELD_RULES out of sync with MachineProfile"


def check_value(key: str, value, rules: dict[str, tuple] = FIELD_RULES):
    """Return ``value`` converted for ``key`` or raise ``ValueError`` saying why."""
    rule = rules[key]
    kind = rule[0]
    if kind == "table":
        return check_kinematics(value)
    if kind == "limits":
        return _limits(key, value)
    if kind == "name":
        if not isinstance(value, str) or not value.strip():
            raise ValueError("expected a name")
        return value.strip()
    if kind == "str":
        if not isinstance(value, str):
            raise ValueError("expected a string")
        return value
    if kind == "choice":
        choices = rule[1]() if callable(rule[1]) else rule[1]   # a registry's names
        if value not in choices:
            raise ValueError(f"expected one of {', '.join(choices)}")
        return value
    if kind == "bool":
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.lower() in ("true", "false"):
            return value.lower() == "true"
        raise ValueError("expected true or false")
    if kind == "optfloat" and (value is None or value == "none"):
        return None
    if kind == "axes":
        if value is None or value == "none":
            return None
        if isinstance(value, str):
            value = [v for v in value.replace("[", "").replace("]", "").split(",") if v.strip()]
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            raise ValueError("expected three numbers [x, y, z]")
        return tuple(_number(key, v, rule, float) for v in value)
    return _number(key, value, rule, int if kind == "int" else float)


def _number(key, value, rule, typ):
    if isinstance(value, bool):
        raise ValueError("expected a number")
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ValueError("expected a number") from None
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError("expected a finite number")
    if typ is int:
        if float(value) != int(value):
            raise ValueError("expected a whole number")
        value = int(value)
    else:
        value = float(value)
    lo, hi, lo_incl = rule[1], rule[2], rule[3]
    if value < lo or (value == lo and not lo_incl) or value > hi:
        op = ">=" if lo_incl else ">"
        raise ValueError(f"must be {op} {lo:g} and <= {hi:g}")
    return value


def check_kinematics(value, base: KinematicsProfile = KinematicsProfile()) -> KinematicsProfile:
    """A :class:`KinematicsProfile` from a ``[kinematics]`` table (``ValueError`` naming the key)."""
    if isinstance(value, KinematicsProfile):
        return value
    if not isinstance(value, dict):
        raise ValueError("expected a [kinematics] table")
    changes = {}
    for k, v in value.items():
        if k not in KINEMATICS_RULES:
            raise ValueError(f"unknown key kinematics.{k} (keys: {', '.join(KINEMATICS_KEYS)})")
        try:
            changes[k] = check_value(k, v, KINEMATICS_RULES)
        except ValueError as exc:
            raise ValueError(f"kinematics.{k}: {exc}") from None
    return replace(base, **changes)


def _limits(key: str, value) -> tuple[float, ...]:
    if isinstance(value, str):
        value = [v for v in value.replace("[", "").replace("]", "").split(",") if v.strip()]
    if not isinstance(value, (list, tuple)) or len(value) not in (0, 2):
        raise ValueError("expected [] (unlimited) or [min, max] in degrees")
    if not value:
        return ()
    lo, hi = (_number(key, v, ("float", -1e6, 1e6, True), float) for v in value)
    if not lo < hi:
        raise ValueError(f"expected min < max, got [{lo:g}, {hi:g}]")
    return (lo, hi)
