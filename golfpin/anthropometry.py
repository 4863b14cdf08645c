"""Body segment parameters of the golfer, scaled from height and mass (de Leva 1996).

de Leva, P. (1996). Adjustments to Zatsiorsky-Seluyanov's segment inertia
parameters. *J. Biomech.* 29(9), 1223-1230, Table 4. Each segment's length is the
reference length scaled by ``height / reference height``; its mass is the mass
fraction times body mass; its centre of mass lies at the CoM fraction of the length
from the proximal end; each principal moment about the CoM is
``mass * (r * length)**2`` with r the radius of gyration (fraction of the length)
about the sagittal, transverse or longitudinal axis.

The paper's model (Brown, McNally & McPhee, section 2.1) uses four rigid bodies:
the torso (upper, mid and lower trunk combined), the lead upper arm, the forearm and
the hand. :class:`GolferSpec` also carries the geometry the paper fixes: torso axis
35 deg from vertical, arm swing plane 70 deg from horizontal, 0.20 m from the torso
axis to the shoulder, straight elbow, 35 deg club-to-hand grip angle.
"""

from __future__ import annotations

import tomllib
from dataclasses import asdict, dataclass
from pathlib import Path

from golfpin.errors import SpecError, check_known_fields, check_pair, check_real, path_kind

#: de Leva (1996) Table 4 reference stature (m) and body mass (kg).
REFERENCE_BODY = {"male": (1.741, 73.0), "female": (1.735, 61.9)}

#: de Leva (1996) Table 4: reference length (mm), mass %, CoM % from the proximal
#: end, radii of gyration % (sagittal, transverse, longitudinal). Trunk segments run
#: top (proximal) to bottom; limb segments shoulder to hand.
DE_LEVA = {
    "male": {
        "upper_trunk": (170.7, 15.96, 29.99, 71.6, 45.4, 65.9),
        "mid_trunk": (215.5, 16.33, 45.02, 48.2, 38.3, 46.8),
        "lower_trunk": (145.7, 11.17, 61.15, 61.5, 55.1, 58.7),
        "upper_arm": (281.7, 2.71, 57.72, 28.5, 26.9, 15.8),
        "forearm": (268.9, 1.62, 45.74, 27.6, 26.5, 12.1),
        "hand": (86.2, 0.61, 79.00, 62.8, 51.3, 40.1),
    },
    "female": {
        "upper_trunk": (142.5, 15.45, 20.77, 74.6, 50.2, 71.8),
        "mid_trunk": (205.3, 14.65, 45.12, 43.3, 35.4, 41.5),
        "lower_trunk": (181.5, 12.47, 49.20, 43.3, 40.2, 44.4),
        "upper_arm": (275.1, 2.55, 57.54, 27.8, 26.0, 14.8),
        "forearm": (264.3, 1.38, 45.59, 26.1, 25.7, 9.4),
        "hand": (78.0, 0.56, 74.74, 53.1, 45.4, 33.5),
    },
}

SEGMENT_NAMES = tuple(DE_LEVA["male"])
TRUNK_SEGMENTS = ("upper_trunk", "mid_trunk", "lower_trunk")


@dataclass(frozen=True)
class Segment:
    """One scaled body segment.

    Attributes
    ----------
    name : str
        de Leva segment name.
    length : float
        Length between the segment's endpoints (m).
    mass : float
        Mass (kg).
    com : float
        Distance of the centre of mass from the proximal endpoint (m).
    i_sagittal, i_transverse, i_longitudinal : float
        Principal moments of inertia about the CoM (kg m^2), about the sagittal
        (front-back), transverse (left-right) and longitudinal axes.
    """

    name: str
    length: float
    mass: float
    com: float
    i_sagittal: float
    i_transverse: float
    i_longitudinal: float


#: Ranges of motion of the model's four joints (deg, in the model's zeros and senses,
#: golfpin.model), from the published measurements digitised with their sources and
#: mapping in ``golfpin/data/range_of_motion.csv`` (argument: docs/range_of_motion.md).
#:
#: ``"literature"`` (default): the cited limits, with golfpin's start at the top of the
#: backswing inside them (:class:`golfpin.swing.SwingConfig`: torso -87, shoulder -30,
#: wrist -35). Torso -87 (the thorax turned at the top of a PGA Tour player's
#: backswing, McTeigue et al. 1994; close to the 77 to 96 deg active maximum of
#: Montgomery et al. 2011) to +87 (by symmetry); shoulder -39.3 (135 deg horizontal
#: adduction, ACSM) to +140.7 (45 deg horizontal abduction, ACSM); forearm -55 to +276
#: (pronation 76 + humeral internal rotation 69, supination 82 + external 104; Boone &
#: Azen 1979); wrist -35 (the start's cock, the paper's; radial deviation is 22 deg,
#: Boone & Azen) to +36 (ulnar deviation, Boone & Azen).
#: ``"paper"``: the limits consistent with the paper's own start, torso at its address
#: angle and shoulder at -70 (``configs/paper.toml``): torso -9.4 (the 96.4 deg active
#: maximum less the 87 deg a tour player has turned at the top), shoulder -75 (the
#: paper's bound), forearm and wrist as above.
#: ``"anatomical"``: the cited limits as measured from address (torso -87, shoulder
#: -39.3, wrist -22), which a start with the wrist cocked 35 deg violates.
#: ``"estimated"``: golfpin's first, uncited estimates (est.).
RANGES_OF_MOTION = {
    "literature": {"torso": (-87.0, 87.0), "shoulder": (-39.3, 140.7),
                   "forearm": (-55.0, 276.0), "wrist": (-35.0, 36.0)},
    "paper": {"torso": (-9.4, 87.0), "shoulder": (-75.0, 140.7),
              "forearm": (-55.0, 276.0), "wrist": (-35.0, 36.0)},
    "anatomical": {"torso": (-87.0, 87.0), "shoulder": (-39.3, 140.7),
                   "forearm": (-55.0, 276.0), "wrist": (-22.0, 36.0)},
    "estimated": {"torso": (-30.0, 120.0), "shoulder": (-130.0, 150.0),
                  "forearm": (-45.0, 135.0), "wrist": (-60.0, 60.0)},
}
ROM_JOINTS = ("torso", "shoulder", "forearm", "wrist")

#: Torque generators of the model's four joints: ``{joint: (max_torque [N m],
#: max_velocity [rad/s], gamma [-], rtd [N m/s])}`` (``<golfpin:torque_generator>``).
#:
#: ``"paper"`` (default): the paper's Table 2 (Balzerson et al.'s bounds; its RTDs).
#: ``"measured"``: the forearm and wrist bounds from measured maximal isometric
#: torques, summed over both arms, since the model's single arm carries the club for
#: both: forearm 29.3 N m = lead supination 16.2 + trail pronation 13.1 (O'Sullivan &
#: Gallwey 2002, J Electromyogr Kinesiol 12:275-285, 24 males); wrist 19.0 N m = twice
#: the ulnar deviation (uncocking) of 9.5 N m (Delp, Grierson & Buchanan 1996,
#: J Biomech 29:1371-1375, 10 males), the trail wrist taken to uncock as the lead one
#: does (est.); their RTDs in Table 2's proportion to the bound (T_m / RTD = 0.05 s,
#: est.: no RTD of these joints is published). The torso, the shoulder and every
#: w_max and gamma stay the paper's (Table 2's shoulder bound lies inside the
#: 195 N m of lead horizontal abduction plus trail adduction measured at 60 deg/s,
#: Clinics 2011 66:313 Table 1; no torque of whole-body axial rotation was found).
TORQUE_GENERATORS = {
    "paper": {"torso": (200.0, 30.0, 3.0, 4000.0), "shoulder": (160.0, 30.0, 3.0, 3200.0),
              "forearm": (90.0, 60.0, 3.0, 1800.0), "wrist": (90.0, 60.0, 3.0, 1800.0)},
    "measured": {"torso": (200.0, 30.0, 3.0, 4000.0), "shoulder": (160.0, 30.0, 3.0, 3200.0),
                 "forearm": (29.3, 60.0, 3.0, 586.0), "wrist": (19.0, 60.0, 3.0, 380.0)},
}
GENERATOR_FIELDS = ("max_torque", "max_velocity", "gamma", "rtd")

#: The two-DoF shoulder's extra joint, ``shoulder_plane``: it tilts the lead arm's
#: swing plane about the torso's lateral axis through the shoulder (0 = the golfer's
#: ``swing_plane``; positive steepens the plane), so that the plane can change during
#: the downswing (the paper's ref. [9], McNally & McPhee 2018, whose two-DoF shoulder
#: it expects to give a more realistic downswing). Its generator is two-way (the plane
#: may be pulled either way): the lead arm's shoulder flexion, 89.9 N m at 0 deg
#: (static, 26 men: "Dynamic shoulder flexion strength for use in occupational risk
#: analysis and clinical assessment", abstract), with the shoulder's w_max, gamma and
#: Table 2 proportion T_m / RTD = 0.05 s (est.: no golf-specific value is published).
#: Its range, +-25 deg about the 70 deg plane (45 to 95 deg from horizontal), keeps the
#: arm's elevation inside the 167 deg flexion norm (Boone & Azen 1979) over the
#: shoulder joint's range of motion (est.: docs/model.md, the two-DoF shoulder).
SHOULDER_PLANE = {"range": (-25.0, 25.0), "generator": (89.9, 30.0, 3.0, 1798.0)}

#: Postures of the golfer joints at the start of the downswing: ``{joint: (angle
#: [deg], rate [rad/s])}`` (``<golfpin:start>``). ``"top"`` (default): the measured top
#: of the backswing, at rest (:class:`GolferSpec`); ``"paper"``: the paper's start.
START_POSTURES = {
    "top": {"torso": (-87.0, 0.0), "shoulder": (-30.0, 0.0), "forearm": (0.0, 0.0),
            "wrist": (-35.0, 0.0)},
    "paper": {"torso": (0.0, 0.0), "shoulder": (-70.0, -2.0), "forearm": (0.0, 0.0),
              "wrist": (-35.0, 0.0)},
}
SHOULDERS = ("one-dof", "two-dof")


def _joint_table(value, field: str, named: dict, base: dict, fields: tuple, ranges: dict,
                 shape: str) -> str | tuple:
    """A named set of ``named``, or a table ``{joint: {field: value}}`` whose missing
    joints and fields keep ``base``'s (``{joint: {field: value}}``), as a hashable
    tuple of ``(joint, *values)`` rows; ``ranges`` gives each field's ``(lower, upper,
    unit)`` and ``shape`` the table's form for the messages."""
    if isinstance(value, str):
        if value not in named:
            raise SpecError(field, value, " or ".join(repr(k) for k in named)
                            + f" or a table {shape}")
        return value
    n = len(fields) + 1
    if isinstance(value, tuple) and all(isinstance(r, tuple) and len(r) == n for r in value):
        value = {r[0]: dict(zip(fields, r[1:], strict=True)) for r in value}
    try:
        items = dict(value).items()
    except (TypeError, ValueError):
        raise SpecError(field, value, f"a named set or a table {shape}") from None
    table = {j: dict(row) for j, row in base.items()}
    for joint, row in items:
        if joint not in table:
            raise SpecError(f"{field}.{joint}", row, f"a joint of {list(table)}")
        if not isinstance(row, dict):
            raise SpecError(f"{field}.{joint}", row, "a table of " + ", ".join(fields))
        for name, v in row.items():
            if name not in fields:
                raise SpecError(f"{field}.{joint}.{name}", v, f"a field of {', '.join(fields)}")
            lo, hi, unit = ranges[name]
            table[joint][name] = check_real(f"{field}.{joint}.{name}", v, lo, hi, unit=unit)
    return tuple((j, *(table[j][f] for f in fields)) for j in table)


_START_RANGES = {"angle": (-360.0, 360.0, "deg"), "rate": (-100.0, 100.0, "rad/s")}


def _start_posture(value) -> str | tuple:
    """A named set of :data:`START_POSTURES`, or a table ``{joint: {angle, rate}}``
    whose missing joints and fields keep the ``"top"`` posture, as a hashable tuple."""
    base = {j: {"angle": a, "rate": r} for j, (a, r) in START_POSTURES["top"].items()}
    base.setdefault("shoulder_plane", {"angle": 0.0, "rate": 0.0})
    return _joint_table(value, "golfer.start", START_POSTURES, base, ("angle", "rate"),
                        _START_RANGES, "{joint = {angle = deg, rate = rad/s}}")


_GENERATOR_RANGES = {"max_torque": (0.0, 5000.0, "N m"), "max_velocity": (0.0, 500.0, "rad/s"),
                     "gamma": (0.0, 100.0, ""), "rtd": (0.0, 1e7, "N m/s")}


def _torque_generators(value) -> str | tuple:
    """A named set of :data:`TORQUE_GENERATORS`, or a table ``{joint: {field: value}}``
    whose missing joints and fields keep the paper's, as a hashable tuple."""
    base = {j: dict(zip(GENERATOR_FIELDS, g, strict=True))
            for j, g in TORQUE_GENERATORS["paper"].items()}
    return _joint_table(value, "golfer.torque_generators", TORQUE_GENERATORS, base,
                        GENERATOR_FIELDS, _GENERATOR_RANGES,
                        "{joint = {max_torque = ..., ...}}")


def _range_of_motion(value) -> str | tuple:
    """A named set of :data:`RANGES_OF_MOTION`, or a table ``{joint: (lower, upper)}``
    (deg) whose missing joints keep the literature values, as a hashable tuple."""
    field = "golfer.range_of_motion"
    if isinstance(value, str):
        if value not in RANGES_OF_MOTION:
            raise SpecError(field, value, " or ".join(repr(k) for k in RANGES_OF_MOTION)
                            + " or a table {joint = [lower, upper]}")
        return value
    if isinstance(value, tuple) and all(isinstance(r, tuple) and len(r) == 3 for r in value):
        value = {j: (lo, hi) for j, lo, hi in value}  # this function's own form, taken back
    try:
        items = dict(value).items()
    except (TypeError, ValueError):
        raise SpecError(field, value, "a named set or a table {joint = [lower, upper]} (deg)") \
            from None
    table = dict(RANGES_OF_MOTION["literature"])
    for joint, pair in items:
        if joint not in ROM_JOINTS:
            raise SpecError(f"{field}.{joint}", pair, f"a joint of {list(ROM_JOINTS)}")
        lo, hi = check_pair(f"{field}.{joint}", pair, -360.0, 360.0, unit="deg")
        if not lo < hi:
            raise SpecError(f"{field}.{joint}", pair, "lower < upper (deg)")
        table[joint] = (lo, hi)
    return tuple((j, *table[j]) for j in ROM_JOINTS)


#: The allowed range of each number of :class:`GolferSpec`: ``field -> (lower, upper,
#: unit)`` (bounds included).
FIELD_RANGES = {"height": (1.0, 2.5, "m"), "mass": (20.0, 250.0, "kg"),
                "torso_tilt": (0, 80, "deg"), "swing_plane": (20, 90, "deg"),
                "grip_angle": (0, 90, "deg"), "address_wrist": (-90, 90, "deg"),
                "shoulder_offset": (0.0, 0.5, "m")}


@dataclass(frozen=True)
class GolferSpec:
    """The golfer: body size and the fixed geometry of the paper's 4-DoF model.

    Parameters
    ----------
    height : float
        Stature (m), 1.0 to 2.5.
    mass : float
        Body mass (kg), 20 to 250.
    sex : str
        ``"male"`` or ``"female"``: which de Leva table scales the segments.
    torso_tilt : float
        Angle of the torso rotation axis from vertical, tilted toward the ball (deg).
        Paper: 35.
    swing_plane : float
        Angle of the lead arm's swing plane from horizontal (deg). Paper: 70.
    shoulder_offset : float
        Distance from the torso axis to the lead shoulder joint (m), half the
        shoulder width. Paper: 0.20.
    grip_angle : float
        Angle between the club and the hand (deg). Paper: 35.
    hip_height : float or None
        Height of the torso pivot (hip joint centre) above the ground (m). ``None``
        (default) places it so that, at the address posture, the sole under the face
        centre touches the ground: golfers set their knee flex and posture so that
        the club soles
        (not in the paper, which does not give the pivot height; est.).
    address_wrist : float
        Wrist angle of the address posture used to place the hip (deg), est. 30.
    range_of_motion : str or table
        The golfer joints' limits, written as the URDF's joint limits: a named set of
        :data:`RANGES_OF_MOTION` (default ``"literature"``, cited) or a table
        ``{joint: (lower, upper)}`` in degrees (missing joints keep the literature).
    torque_generators : str or table
        The joints' torque generators, written as the URDF's
        ``<golfpin:torque_generator>``: a named set of :data:`TORQUE_GENERATORS`
        (default ``"paper"``, Table 2) or a table ``{joint: {max_torque, max_velocity,
        gamma, rtd}}`` (N m, rad/s, -, N m/s; missing joints and fields keep the
        paper's).
    start : str or table
        The posture at the start of the downswing, written as each joint's
        ``<golfpin:start>``: a named set of :data:`START_POSTURES` (default ``"top"``,
        the measured top at rest; ``"paper"``, the paper's) or a table ``{joint: {angle
        [deg], rate [rad/s]}}`` (missing entries keep ``"top"``'s).
    shoulder : str
        ``"one-dof"`` (default, the paper's: the lead arm swings in a plane fixed in the
        torso) or ``"two-dof"``: a ``shoulder_plane`` joint tilts that plane
        (:data:`SHOULDER_PLANE`).
    """

    height: float = 1.74
    mass: float = 73.0
    sex: str = "male"
    torso_tilt: float = 35.0
    swing_plane: float = 70.0
    shoulder_offset: float = 0.20
    grip_angle: float = 35.0
    hip_height: float | None = None
    address_wrist: float = 30.0
    range_of_motion: str | tuple = "literature"
    torque_generators: str | tuple = "paper"
    start: str | tuple = "top"
    shoulder: str = "one-dof"

    def __post_init__(self):
        object.__setattr__(self, "range_of_motion", _range_of_motion(self.range_of_motion))
        object.__setattr__(self, "torque_generators",
                           _torque_generators(self.torque_generators))
        object.__setattr__(self, "start", _start_posture(self.start))
        if self.shoulder not in SHOULDERS:
            raise SpecError("golfer.shoulder", self.shoulder,
                            " or ".join(repr(x) for x in SHOULDERS))
        for name, (lo, hi, unit) in FIELD_RANGES.items():
            object.__setattr__(self, name, check_real(f"golfer.{name}", getattr(self, name),
                                                      lo, hi, lo_open=False, unit=unit))
        if self.sex not in DE_LEVA:
            raise SpecError("golfer.sex", self.sex, "'male' or 'female'")
        if self.hip_height is not None:
            object.__setattr__(self, "hip_height", check_real(
                "golfer.hip_height", self.hip_height, 0.3, 1.5, lo_open=False, unit="m"))
        plane = self.start_posture()["shoulder_plane"]
        # every start table holds the joint at rest (to_dict writes it so), so a one-dof
        # golfer's start may name it only at its rest, where it does nothing
        if self.shoulder != "two-dof" and plane != (0.0, 0.0):
            raise SpecError("golfer.start.shoulder_plane",
                            {"angle": plane[0], "rate": plane[1]}, "left out: the joint "
                            "exists only with golfer.shoulder = 'two-dof'")
        limits = {**self.joint_limits(), "shoulder_plane": SHOULDER_PLANE["range"]}
        for joint, (angle, _) in self.start_posture().items():
            lo, hi = limits[joint]
            if not lo - 1e-9 <= angle <= hi + 1e-9:
                named = f"'{self.start}'" if isinstance(self.start, str) else "a table"
                source = ("the two-dof shoulder's" if joint == "shoulder_plane"
                          else "golfer.range_of_motion's")
                hint = ("; the paper's start needs range_of_motion = 'paper'"
                        if self.start == "paper" else "")
                raise SpecError(f"golfer.start.{joint}", angle,
                                f"within {source} [{lo:g}, {hi:g}] deg (the start is "
                                f"{named}{hint})")

    def segment(self, name: str) -> Segment:
        """The de Leva segment ``name`` scaled to this golfer."""
        ref_len, mass_pc, com_pc, r_sag, r_trans, r_long = DE_LEVA[self.sex][name]
        ref_height, _ = REFERENCE_BODY[self.sex]
        length = ref_len / 1000.0 * self.height / ref_height
        m = mass_pc / 100.0 * self.mass

        def moment(r_pc: float) -> float:
            return m * (r_pc / 100.0 * length) ** 2

        return Segment(name, length, m, com_pc / 100.0 * length,
                       moment(r_sag), moment(r_trans), moment(r_long))

    def segments(self) -> dict[str, Segment]:
        """All six de Leva segments the model uses, scaled."""
        return {n: self.segment(n) for n in SEGMENT_NAMES}

    def joint_limits(self) -> dict[str, tuple[float, float]]:
        """``{joint: (lower, upper)}`` in degrees, for the URDF."""
        if isinstance(self.range_of_motion, str):
            return dict(RANGES_OF_MOTION[self.range_of_motion])
        return {j: (lo, hi) for j, lo, hi in self.range_of_motion}

    def generators(self) -> dict[str, tuple[float, float, float, float]]:
        """``{joint: (max_torque, max_velocity, gamma, rtd)}`` for the URDF."""
        if isinstance(self.torque_generators, str):
            return dict(TORQUE_GENERATORS[self.torque_generators])
        return {j: tuple(g) for j, *g in self.torque_generators}

    def start_posture(self) -> dict[str, tuple[float, float]]:
        """``{joint: (angle [deg], rate [rad/s])}`` at the start of the downswing."""
        if isinstance(self.start, str):
            return {"shoulder_plane": (0.0, 0.0), **START_POSTURES[self.start]}
        return {j: (a, r) for j, a, r in self.start}

    def address_posture(self) -> dict[str, float]:
        """``{joint: angle [deg]}`` at address: the model's zeros (golfpin.model), the
        forearm at 90 and the wrist at ``address_wrist``."""
        return {"torso": 0.0, "shoulder_plane": 0.0, "shoulder": 0.0, "forearm": 90.0,
                "wrist": self.address_wrist}

    def to_dict(self) -> dict:
        d = asdict(self)
        if not isinstance(self.range_of_motion, str):
            d["range_of_motion"] = {j: [lo, hi] for j, lo, hi in self.range_of_motion}
        if not isinstance(self.torque_generators, str):
            d["torque_generators"] = {j: dict(zip(GENERATOR_FIELDS, g, strict=True))
                                      for j, *g in self.torque_generators}
        if not isinstance(self.start, str):
            d["start"] = {j: {"angle": a, "rate": r} for j, a, r in self.start}
        return d

    @classmethod
    def from_dict(cls, data: dict) -> GolferSpec:
        check_known_fields("golfer", data, cls)
        return cls(**data)


def load_toml(path: str | Path, name: str = "config") -> dict:
    """Read a TOML configuration file, with an error that names the file (as ``name``:
    the option or argument that gave it)."""
    p = Path(path)
    kind = path_kind(p)
    if kind is not None:  # a FIFO or a device would hang the read or fill the memory
        raise SpecError(name, str(p), f"a TOML file (it is {kind})")
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise SpecError(name, str(p), "an existing TOML file") from None
    except OSError as exc:
        raise SpecError(name, str(p), f"a readable TOML file ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(name, str(p), f"UTF-8 text (byte {exc.start} is not)") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(name, str(p), f"valid TOML ({exc})") from None
