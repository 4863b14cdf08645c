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

from golfpin.errors import SpecError, check_known_fields, check_pair, check_real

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
#: ``"literature"`` (default): the cited limits, made consistent with the paper's
#: start at the top of the backswing, which already sits at or past end range in the
#: backswing direction. Torso -9.4 (the thorax's active maximum rotation re ground,
#: 96.4 deg, Montgomery et al. 2011, less the 87 deg a PGA Tour player has turned at
#: the top, McTeigue et al. 1994) to +87 (by symmetry); shoulder -75 (the paper's
#: own bound; the cross-body norm of 135 deg horizontal adduction maps to -39.3, and
#: the paper starts at -70) to +140.7 (45 deg horizontal abduction, ACSM); forearm
#: -55 to +276 (pronation 76 + humeral internal rotation 69, supination 82 + external
#: 104; Boone & Azen 1979); wrist -35 (the paper's start; radial deviation is 22 deg,
#: Boone & Azen, exceeded by the start) to +36 (ulnar deviation, Boone & Azen).
#: ``"anatomical"``: the cited limits as measured from address (torso -87, shoulder
#: -39.3, wrist -22), which the paper's initial posture violates (shoulder and wrist).
#: ``"estimated"``: golfpin's first, uncited estimates (est.).
RANGES_OF_MOTION = {
    "literature": {"torso": (-9.4, 87.0), "shoulder": (-75.0, 140.7),
                   "forearm": (-55.0, 276.0), "wrist": (-35.0, 36.0)},
    "anatomical": {"torso": (-87.0, 87.0), "shoulder": (-39.3, 140.7),
                   "forearm": (-55.0, 276.0), "wrist": (-22.0, 36.0)},
    "estimated": {"torso": (-30.0, 120.0), "shoulder": (-130.0, 150.0),
                  "forearm": (-45.0, 135.0), "wrist": (-60.0, 60.0)},
}
ROM_JOINTS = ("torso", "shoulder", "forearm", "wrist")


def _range_of_motion(value) -> str | tuple:
    """A named set of :data:`RANGES_OF_MOTION`, or a table ``{joint: (lower, upper)}``
    (deg) whose missing joints keep the literature values, as a hashable tuple."""
    field = "golfer.range_of_motion"
    if isinstance(value, str):
        if value not in RANGES_OF_MOTION:
            raise SpecError(field, value, " or ".join(repr(k) for k in RANGES_OF_MOTION)
                            + " or a table {joint = [lower, upper]}")
        return value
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

    def __post_init__(self):
        object.__setattr__(self, "range_of_motion", _range_of_motion(self.range_of_motion))
        for name, lo, hi, unit in (("height", 1.0, 2.5, "m"), ("mass", 20.0, 250.0, "kg"),
                                   ("torso_tilt", 0, 80, "deg"), ("swing_plane", 20, 90, "deg"),
                                   ("grip_angle", 0, 90, "deg"),
                                   ("address_wrist", -90, 90, "deg"),
                                   ("shoulder_offset", 0.0, 0.5, "m")):
            object.__setattr__(self, name, check_real(f"golfer.{name}", getattr(self, name),
                                                      lo, hi, lo_open=False, unit=unit))
        if self.sex not in DE_LEVA:
            raise SpecError("golfer.sex", self.sex, "'male' or 'female'")
        if self.hip_height is not None:
            object.__setattr__(self, "hip_height", check_real(
                "golfer.hip_height", self.hip_height, 0.3, 1.5, lo_open=False, unit="m"))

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

    def to_dict(self) -> dict:
        d = asdict(self)
        if not isinstance(self.range_of_motion, str):
            d["range_of_motion"] = {j: [lo, hi] for j, lo, hi in self.range_of_motion}
        return d

    @classmethod
    def from_dict(cls, data: dict) -> GolferSpec:
        check_known_fields("golfer", data, cls)
        return cls(**data)


def load_toml(path: str | Path, name: str = "config") -> dict:
    """Read a TOML configuration file, with an error that names the file (as ``name``:
    the option or argument that gave it)."""
    p = Path(path)
    if p.is_dir():
        raise SpecError(name, str(p), "a TOML file (it is a directory)")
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
