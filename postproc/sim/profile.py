"""Machine profiles: the controller facts the motion model needs.

A profile is a frozen dataclass loaded from TOML (built-in names live in
``postproc/sim/profiles/*.toml``; ``--machine FILE`` loads any file) with
``--machine-set key=value`` overrides (:func:`postproc.sim.profiles.load_profile`).
Units are in the key names.  Each key is declared once on its field, with its
range or choices (:func:`postproc.settings.setting`); :func:`check_value` checks
a value by that declaration (RP602 on an impossible value, added by the
loaders) and ``postproc.config`` checks the ``[machine]`` table of a settings
file by the same declarations.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from ..settings import SettingError, check, check_table, declared, setting


def transition_names() -> tuple[str, ...]:
    """What ``transition`` accepts: the registered corner models (``repost.corner_models.v1``)."""
    from .corner_models import model_names

    return model_names()


KINEMATICS_XYZ = "xyz"                         # no rotary axes (the default)


def _limits(value: tuple[float, ...]) -> tuple[float, ...]:
    """An axis range: ``()`` (unlimited) or ``(min, max)`` with min < max."""
    if len(value) not in (0, 2):
        raise ValueError("expected [] (unlimited) or [min, max] in degrees")
    if value and not value[0] < value[1]:
        raise ValueError(f"expected min < max, got [{value[0]:g}, {value[1]:g}]")
    return value


def _length(doc: str) -> float:
    return setting(0.0, doc, ge=-1e6, le=1e6)


def _axis_range(axis: str) -> tuple[float, ...]:
    return setting((), f"{axis} axis range [min, max] in degrees; [] = unlimited",
                   ge=-1e6, le=1e6, validator=_limits)


@dataclass(frozen=True)
class KinematicsProfile:
    """The ``[kinematics]`` table: the machine family and where its axes are (docs/kinematics.md).

    Lengths in mm from program zero (``*_rot_point``: the C axis centre) or from
    the C centre (``*_offset``: the tilting axis centre); limits ``()`` = unlimited.
    """

    type: str = setting(KINEMATICS_XYZ, 'machine family: "xyz", "xyzac-trt", "xyzbc-trt" or '
                        "a plugin's", nonempty=True)
    x_rot_point: float = _length("C axis centre from program zero, X, mm")
    y_rot_point: float = _length("C axis centre from program zero, Y, mm")
    z_rot_point: float = _length("C axis centre from program zero, Z, mm")
    x_offset: float = _length("xyzbc-trt: B axis centre from the C centre, X, mm")
    y_offset: float = _length("xyzac-trt: A axis centre from the C centre, Y, mm")
    z_offset: float = _length("tilting axis centre from the C centre, Z, mm")
    conventional_directions: bool = setting(False, "ISO 841 directions (LinuxCNC con = +1)")
    a_limits_deg: tuple[float, ...] = _axis_range("A")
    b_limits_deg: tuple[float, ...] = _axis_range("B")
    c_limits_deg: tuple[float, ...] = _axis_range("C")
    rtcp: bool = setting(False, "the controller does tool-centre-point control")
    retract_mm: float = setting(20.0, "retract along the tool axis for a rotary flip",
                                gt=0.0, le=1e4)

    @property
    def has_rotary(self) -> bool:
        return self.type != KINEMATICS_XYZ


KINEMATICS_KEYS = tuple(f.name for f in fields(KinematicsProfile))
VELOCITY_PROFILES = ("scurve", "trapezoid")
PLANNERS = ("generic", "linuxcnc")


@dataclass(frozen=True)
class MachineProfile:
    """Controller description (see docs/motion-model.md for every key)."""

    name: str = setting("custom", "profile name")
    description: str = setting("", "one line about the machine")
    interpolation_period_s: float = setting(0.002, "T: interpolation / servo period",
                                            gt=1e-5, le=0.1)
    max_feed_mm_min: float = setting(10000.0, "F_max for feed moves", gt=0.0, le=1e6)
    rapid_feed_mm_min: float = setting(20000.0, "G0 traverse speed", gt=0.0, le=1e6)
    max_accel_mm_s2: float = setting(1000.0, "tangential acceleration limit", gt=0.0, le=1e6)
    max_jerk_mm_s3: float = setting(20000.0, "tangential jerk limit (S-curve)", gt=0.0, le=1e9)
    corner_accel_mm_s2: float = setting(1000.0, "A of the corner (normal) acceleration limit",
                                        gt=0.0, le=1e6)
    transition: str = setting("arc", "corner transition model", choices=transition_names)
    corner_tolerance_mm: float = setting(0.01, "eps: allowed corner-blend deviation",
                                         ge=0.0, le=10.0)
    lookahead_blocks: int = setting(100, "planner window", ge=1, le=1_000_000)
    min_block_time_s: float = setting(0.001, "block processing time", ge=0.0, le=1.0)
    blend_fraction: float = setting(0.5, "share of each neighbour a blend may use",
                                    gt=0.0, le=0.5)
    blend_accel_fraction: float = setting(1.0, "share of max accel along arcs and blend arcs",
                                          gt=0.0, le=1.0)
    axis_max_accel_mm_s2: tuple[float, float, float] | None = setting(
        None, "per-axis acceleration limits [x, y, z]", gt=0.0, le=1e6)
    servo_kv_1_s: float | None = setting(None, "position loop gain Kv (1/s); none: no servo "
                                         "model", gt=0.0, le=1e4)
    servo_feedforward: float = setting(0.0, "velocity feed-forward fraction", ge=0.0, le=1.0)
    assumptions: str = setting("", "which values are assumed, not documented")
    # --- added by the motion model (issue 4) ---
    velocity_profile: str = setting("scurve", "scurve (7-phase, jerk-limited) or trapezoid",
                                    choices=VELOCITY_PROFILES)
    planner: str = setting("generic", "generic or linuxcnc (tp.c corner rules)",
                           choices=PLANNERS)
    arc_normal_accel_fraction: float = setting(
        1.0, "share of corner_accel for v <= sqrt(a R) on arcs", gt=0.0, le=1.0)
    kink_ratio: float = setting(0.0, "LinuxCNC ARC_BLEND_KINK_RATIO (0: off)", ge=0.0, le=1.0)
    stop_overhead_s: float = setting(0.0, "dead time added at every exact stop",
                                     ge=0.0, le=10.0)
    lookahead_counts_blends: bool = setting(False, "a blend arc is a planner segment of its own")
    min_corner_angle_deg: float = setting(0.0, "joints turning less than this are free "
                                          "(alpha = 0)", ge=0.0, le=10.0)
    blend_overhead_s: float = setting(0.0, "time added per blended corner (calibrated, "
                                      "LinuxCNC)", ge=0.0, le=1.0)
    blend_overhead_exponent: float = setting(1.5, "weight (1 - v_corner / F) ** exponent",
                                             ge=0.0, le=10.0)
    naivecam: bool = setting(False, "merge collinear G1 chains (LinuxCNC canon, G64 Q = P)")
    kink_half_accel: bool = setting(False, "LinuxCNC: half acceleration next to tangent kinks")
    kinematics: KinematicsProfile = setting(KinematicsProfile(), "the [kinematics] table "
                                            "(issue 13)")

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


FIELD_NAMES = tuple(f.name for f in fields(MachineProfile))


def check_value(key: str, value, cls: type = MachineProfile):
    """``value`` converted for the profile key ``key`` (of ``cls``: MachineProfile or
    KinematicsProfile), by its declaration; ``ValueError`` saying why not.  Strings
    may spell numbers and booleans (``--machine-set`` values)."""
    return check(declared(cls)[key], value, text=True)


def check_kinematics(value, base: KinematicsProfile = KinematicsProfile()) -> KinematicsProfile:
    """A :class:`KinematicsProfile` from a ``[kinematics]`` table over ``base``
    (``ValueError`` naming the key)."""
    if isinstance(value, KinematicsProfile):
        return value
    try:
        return replace(base, **check_table(KinematicsProfile, value, text=True))
    except SettingError as exc:
        if not exc.key:
            raise ValueError("expected a [kinematics] table") from None
        key = ".".join(exc.key)
        if exc.unknown:
            raise ValueError(f"unknown key kinematics.{key} "
                             f"(keys: {', '.join(KINEMATICS_KEYS)})") from None
        raise ValueError(f"kinematics.{key}: {exc}") from None
