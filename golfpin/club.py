"""The driver: head, shaft stiffness profile and the shaft's segmentation.

The paper (section 2.2) models the shaft as a Rayleigh beam with EI given by a
6th-order polynomial fitted to manufacturer data, Young's modulus scaled by 1.5,
and a rigid head. golfpin replaces the continuous beam by ``segments`` rigid
bodies joined by pairs of revolute bending joints (lead/lag and toe-down), each with
a torsional spring from EI and a stiffness-proportional damper (the paper's 6e-3 s).

Discretisation. The flexible span runs from the grip point ``s_c`` (where the hand
holds the club, at the hand's centre of mass as in the paper) to the shaft tip ``L``.
It is cut into ``N`` equal intervals of length ``h``; the joints sit at the interval
midpoints ``x_j = s_c + (j + 1/2) h`` with stiffness ``k_j = scale * EI(x_j) / h``.
The static tip deflection under a tip force F is then ``F * sum_j (L - x_j)^2 / k_j``,
the midpoint rule for the Euler-Bernoulli ``F * int (L - x)^2 / EI dx``, so the
segmented shaft converges to the beam at second order in ``h``. Body ``j`` spans
``[x_j, x_{j+1}]`` (the last to the tip, carrying the head); the butt piece
``[0, x_0]`` is rigid with the hand.

Numbers marked "est." are engineering estimates (the paper fits its shaft to
manufacturer data that are not public): a typical stiff graphite driver whose first
bending frequency, clamped 0.13 m below the butt with the head at the tip, is about
4.3 Hz (256 cpm; driver shafts measure about 4.0 to 4.8 Hz on a frequency analyser).
Each is a field and can be changed.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from golfpin.errors import SpecError, check_int, check_known_fields, check_real

#: Default EI profile before the 1.5 scale: (s from the butt in m, EI in N m^2), est.
DEFAULT_EI_TABLE = (
    (0.00, 75.0), (0.20, 64.0), (0.40, 50.0), (0.60, 36.0),
    (0.80, 23.0), (1.00, 14.0), (1.10, 11.0),
)

#: The driver head of the Waterloo/Ping impact study (Proceedings 2020, 49(1):47), the
#: one home of these numbers: mass (kg), inertia about its CoM (g cm^2) and CoM from
#: the face centre (mm), both in the impact model's head frame (x the face normal,
#: y toward the heel, z toward the crown; axes other than the normal est.).
DEFAULT_HEAD_MASS = 0.204
DEFAULT_HEAD_COM_MM = (-42.3, 2.9, 1.0)
DEFAULT_HEAD_INERTIA_GCM2 = (
    (2843.0, -733.0, 530.2),
    (-733.0, 5679.0, 0.5),
    (530.2, 0.5, 4085.0),
)

#: The impact model's head frame (x face normal, y heel, z crown) from golfpin's face
#: frame (x face normal, y toe, z = x cross y): a half turn about the normal.
FACE_TO_HEAD = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class ShaftBody:
    """Mass properties of one rigid piece of the club, in the club frame.

    Attributes
    ----------
    s0, s1 : float
        Span along the shaft from the butt (m).
    mass : float
        Mass (kg).
    com : float
        CoM position along the shaft from the butt (m).
    i_transverse, i_axial : float
        Moments of inertia about the CoM, about a transverse axis and about the shaft
        axis (kg m^2).
    """

    s0: float
    s1: float
    mass: float
    com: float
    i_transverse: float
    i_axial: float


def _numbers(value) -> np.ndarray | None:
    """``value`` as a float array, or None where it is not a rectangular array of
    numbers (ragged rows, strings), for the caller's SpecError."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None


#: The allowed range of each number of :class:`ClubSpec`: ``field -> (lower, upper,
#: unit, lower bound open)``. The length's upper bound is the rules of golf's 48 in
#: (R&A / USGA Equipment Rules, Part 2, 1c); the others are what a driver can be.
FIELD_RANGES = {
    "length": (0.5, 1.2192, "m", True), "hosel_height": (0, 0.2, "m", False),
    "head_mass": (0, 1.0, "kg", True), "loft": (0, 60, "deg", False),
    "lie": (30, 80, "deg", False), "face_toe": (-0.1, 0.1, "m", False),
    "face_height": (-0.1, 0.1, "m", False), "face_progression": (-0.1, 0.1, "m", False),
    "shaft_mass": (0, 0.5, "kg", True), "grip_mass": (0, 0.5, "kg", False),
    "grip_length": (0, 0.5, "m", False), "butt_diameter": (0, 0.05, "m", True),
    "tip_diameter": (0, 0.05, "m", True), "modulus_scale": (0, 100, "", True),
    "damping_ratio": (0, 1, "s", False),
}


@dataclass(frozen=True)
class ClubSpec:
    """A driver.

    Parameters
    ----------
    length : float
        Club length from the butt to the heel's ground point along the shaft axis
        (m). est. 1.143 (45 in); the USGA limit is 48 in.
    hosel_height : float
        Distance along the shaft axis from the shaft tip to the heel's ground point
        (m), est. 0.043; the shaft is ``length - hosel_height`` long.
    head_mass : float
        Head mass (kg). 0.204 (Waterloo/Ping study).
    head_inertia : tuple
        3x3 inertia about the head CoM (g cm^2) in the head frame of
        :mod:`golfpin.ball.impact`: x the outward face normal, y toward the heel, z
        toward the crown (the Waterloo table's axes other than the normal are not
        published; this reading is est. and shared with ``golfpin.ball.Head``).
    head_com : tuple
        Head CoM from the face centre in that head frame (mm); negative x is behind
        the face. [-42.3, 2.9, 1.0] (Waterloo).
    loft, lie : float
        Loft 9.8 deg (Waterloo) and lie 58 deg (est.).
    face_toe, face_height, face_progression : float
        Face centre from the heel's ground point (m): along the sole line toward the
        toe (est. 0.040), up from the sole line (est. 0.030), and ahead of the shaft
        axis toward the target (est. 0.020).
    shaft_mass, grip_mass, grip_length : float
        Graphite shaft 0.065 kg, grip 0.050 kg over 0.26 m from the butt (est.).
    butt_diameter, tip_diameter : float
        Shaft outer diameter, 15.5 and 8.5 mm (est.). The shaft's mass per length is
        taken proportional to the diameter (constant wall, est.).
    grip_point : float
        Where the hand holds the club, from the butt (m): the hand's CoM, est. 0.07.
    ei_table : tuple
        (s in m, EI in N m^2) pairs before the modulus scale; a 6th-order (or lower,
        if fewer points) polynomial is fitted through them, as the paper does.
    modulus_scale : float
        Young's modulus scale, 1.5 (paper, after [18]).
    damping_ratio : float
        Stiffness-proportional damping coefficient (s): c = damping_ratio * k,
        6e-3 s (paper).
    segments : int
        Number of flexible shaft segments, 1 to 40; each adds two DoF.
    """

    length: float = 1.143
    hosel_height: float = 0.043
    head_mass: float = DEFAULT_HEAD_MASS
    head_inertia: tuple = DEFAULT_HEAD_INERTIA_GCM2
    head_com: tuple = DEFAULT_HEAD_COM_MM
    loft: float = 9.8
    lie: float = 58.0
    face_toe: float = 0.040
    face_height: float = 0.030
    face_progression: float = 0.020
    shaft_mass: float = 0.065
    grip_mass: float = 0.050
    grip_length: float = 0.26
    butt_diameter: float = 0.0155
    tip_diameter: float = 0.0085
    grip_point: float = 0.07
    ei_table: tuple = DEFAULT_EI_TABLE
    modulus_scale: float = 1.5
    damping_ratio: float = 6e-3
    segments: int = 1

    def __post_init__(self):
        set_ = object.__setattr__
        for name, (lo, hi, unit, lo_open) in FIELD_RANGES.items():
            set_(self, name, check_real(f"club.{name}", getattr(self, name), lo, hi,
                                        lo_open=lo_open, unit=unit))
        set_(self, "segments", check_int("club.segments", self.segments, 1, 40))
        shaft = self.length - self.hosel_height
        # half the shaft, computed: a relative 1e-12 admits the value as written
        set_(self, "grip_point",
             check_real("club.grip_point", self.grip_point, 0, 0.5 * shaft * (1 + 1e-12),
                        lo_open=False, unit="m"))
        inertia = _numbers(self.head_inertia)
        if inertia is None or inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)) \
                or not np.allclose(inertia, inertia.T) \
                or np.any(np.linalg.eigvalsh(inertia) <= 0):
            raise SpecError("club.head_inertia", self.head_inertia,
                            "a symmetric positive definite 3x3 matrix (g cm^2)")
        p = np.sort(np.linalg.eigvalsh(inertia))
        if p[2] > p[0] + p[1] + 1e-9 * p[2]:  # what any rigid body's principal moments meet
            raise SpecError("club.head_inertia", self.head_inertia,
                            "the inertia of a rigid body (principal moments satisfying the "
                            f"triangle inequality; these are {p[0]:.4g}, {p[1]:.4g}, "
                            f"{p[2]:.4g} g cm^2)")
        set_(self, "head_inertia", tuple(tuple(float(x) for x in row) for row in inertia))
        com = _numbers(self.head_com)
        if com is None or com.shape != (3,) or not np.all(np.isfinite(com)):
            raise SpecError("club.head_com", self.head_com, "three finite numbers (mm)")
        set_(self, "head_com", tuple(float(x) for x in com))
        table = _numbers(self.ei_table)
        if table is None or table.ndim != 2 or table.shape[1] != 2 or table.shape[0] < 2 \
                or not np.all(np.isfinite(table)):
            raise SpecError("club.ei_table", self.ei_table,
                            "at least two (s [m], EI [N m^2]) pairs")
        if np.any(np.diff(table[:, 0]) <= 0):  # a fit through two EIs at one s is no profile
            raise SpecError("club.ei_table", self.ei_table,
                            "(s [m], EI [N m^2]) pairs with s strictly increasing")
        set_(self, "ei_table", tuple((float(s), float(e)) for s, e in table))
        s = np.linspace(self.grip_point, self.shaft_length, 201)
        if np.any(self.ei(s, scaled=False) <= 0):
            bad = float(s[np.argmin(self.ei(s, scaled=False))])
            raise SpecError("club.ei_table", self.ei_table,
                            f"a profile with EI > 0 N m^2 along the whole shaft "
                            f"(the fit is not positive at s = {bad:.3f} m)")

    # ---------------------------------------------------------------- geometry
    @property
    def shaft_length(self) -> float:
        """Shaft length from the butt to the tip (m)."""
        return self.length - self.hosel_height

    def ei_polynomial(self) -> np.polynomial.Polynomial:
        """Polynomial EI(s) before the modulus scale (N m^2, s in m from the butt).

        Least-squares fit of degree ``min(6, points - 1)``: with the default seven
        points it interpolates them exactly.
        """
        table = np.asarray(self.ei_table)
        deg = min(6, len(table) - 1)
        return np.polynomial.Polynomial.fit(table[:, 0], table[:, 1], deg)

    def ei(self, s, scaled: bool = True):
        """Bending stiffness EI at ``s`` from the butt (N m^2), scaled by default."""
        value = self.ei_polynomial()(np.asarray(s, dtype=float))
        return value * self.modulus_scale if scaled else value

    def joint_positions(self) -> np.ndarray:
        """Positions of the bending joints along the shaft from the butt (m)."""
        h = (self.shaft_length - self.grip_point) / self.segments
        return self.grip_point + (np.arange(self.segments) + 0.5) * h

    def joint_stiffness(self) -> np.ndarray:
        """Torsional stiffness of each bending joint, both planes (N m / rad)."""
        h = (self.shaft_length - self.grip_point) / self.segments
        return self.ei(self.joint_positions()) / h

    def joint_damping(self) -> np.ndarray:
        """Damping of each bending joint (N m s / rad), ``damping_ratio * k``."""
        return self.damping_ratio * self.joint_stiffness()

    # ---------------------------------------------------------------- mass
    def diameter(self, s):
        """Shaft outer diameter at ``s`` (m), linear from butt to tip."""
        s = np.asarray(s, dtype=float)
        return self.butt_diameter + (self.tip_diameter - self.butt_diameter) * s / self.shaft_length

    def _line_density(self, s):
        s = np.asarray(s, dtype=float)
        d = self.diameter(s)
        # shaft: proportional to diameter, normalised to shaft_mass
        mean_d = 0.5 * (self.butt_diameter + self.tip_diameter)
        lam = self.shaft_mass / self.shaft_length * d / mean_d
        if self.grip_length > 0:
            lam = lam + np.where(s <= self.grip_length, self.grip_mass / self.grip_length, 0.0)
        return lam

    def body(self, s0: float, s1: float) -> ShaftBody:
        """Mass properties of the rigid piece of shaft and grip over ``[s0, s1]``."""
        # Gauss-Legendre on each side of the grip's end, where the density jumps.
        cuts = sorted({s0, s1, *([self.grip_length] if s0 < self.grip_length < s1 else [])})
        x, w = np.polynomial.legendre.leggauss(12)
        ss, ww = [], []
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            ss.append(0.5 * (b - a) * x + 0.5 * (a + b))
            ww.append(0.5 * (b - a) * w)
        s = np.concatenate(ss)
        w = np.concatenate(ww)
        lam = self._line_density(s)
        m = float(np.sum(w * lam))
        c = float(np.sum(w * lam * s) / m)
        r2 = (0.5 * self.diameter(s)) ** 2
        # thin-walled tube: axial m r^2, transverse m r^2 / 2 plus the rod term
        i_ax = float(np.sum(w * lam * r2))
        i_tr = float(np.sum(w * lam * ((s - c) ** 2 + 0.5 * r2)))
        return ShaftBody(s0, s1, m, c, i_tr, i_ax)

    def bodies(self) -> list[ShaftBody]:
        """The butt piece (rigid with the hand) and the ``segments`` flexible bodies."""
        x = self.joint_positions()
        edges = [0.0, *x.tolist(), self.shaft_length]
        return [self.body(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True)]

    def head_inertia_si(self) -> np.ndarray:
        """Head inertia about its CoM in the face frame (kg m^2)."""
        return np.asarray(self.head_inertia) * 1e-7

    @property
    def total_mass(self) -> float:
        """Club mass: shaft, grip and head (kg)."""
        return self.shaft_mass + self.grip_mass + self.head_mass

    def to_dict(self) -> dict:
        d = asdict(self)
        d["head_inertia"] = [list(r) for r in self.head_inertia]
        d["head_com"] = list(self.head_com)
        d["ei_table"] = [list(r) for r in self.ei_table]
        return d

    @classmethod
    def from_dict(cls, data: dict) -> ClubSpec:
        check_known_fields("club", data, cls)
        return cls(**data)
