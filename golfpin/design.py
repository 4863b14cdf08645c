"""Design fields: the numbers of ``[golfer]`` and ``[club]`` that build the URDF, as
parameters of the swing problem.

A design field (``club.head_mass``, ``club.loft``, ``golfer.height``, ...) reaches
the dynamics through the URDF builder (:func:`golfpin.urdf.build_urdf`): de Leva
scaling, the shaft's segments and springs, the head's placement. That builder is
numpy, so golfpin differentiates it by central differences (one-sided at an end of
a field's allowed range; each build takes about 13 ms) and hands the swing problem
the model's numbers as expressions that are exact to first order around the design
``p0``:

    theta(p) = theta(p0) + dtheta/dp (p - p0),

``theta`` every placement, mass, centre of mass and inertia of the Pinocchio model,
the frames' placements, the shaft's stiffness and damping and the head's mass,
inertia and face offset. With ``p`` a static parameter of the swing phase the NLP
then holds the design: fixed at ``p0`` its derivatives give the sensitivities of the
optimum (:mod:`golfpin.sensitivity`, exact), free within bounds it fits the club
(:mod:`golfpin.fit`, re-linearised at each new ``p`` until ``p`` stops moving, so
that the fitted optimum is the exact model's).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import casadi as ca
import numpy as np

from golfpin.anthropometry import FIELD_RANGES as GOLFER_RANGES
from golfpin.anthropometry import GolferSpec
from golfpin.casadi_aba import _snap
from golfpin.club import FIELD_RANGES as CLUB_RANGES
from golfpin.club import ClubSpec
from golfpin.errors import SpecError

#: The typical step of each field for the sensitivity table: ``field -> (step,
#: label)``; a ``None`` step is 10 % of the field's value.
STEPS = {
    "club.head_mass": (0.010, "10 g"), "club.length": (0.0254, "1 in"),
    "club.loft": (1.0, "1 deg"), "club.lie": (1.0, "1 deg"),
    "club.modulus_scale": (None, "10 %"), "club.shaft_mass": (0.010, "10 g"),
    "club.grip_mass": (0.010, "10 g"), "club.hosel_height": (0.005, "5 mm"),
    "club.face_toe": (0.005, "5 mm"), "club.face_height": (0.005, "5 mm"),
    "club.face_progression": (0.005, "5 mm"), "club.grip_length": (0.01, "1 cm"),
    "club.butt_diameter": (0.001, "1 mm"), "club.tip_diameter": (0.001, "1 mm"),
    "club.damping_ratio": (None, "10 %"),
    "golfer.height": (0.01, "1 cm"), "golfer.mass": (1.0, "1 kg"),
    "golfer.torso_tilt": (1.0, "1 deg"), "golfer.swing_plane": (1.0, "1 deg"),
    "golfer.grip_angle": (1.0, "1 deg"), "golfer.address_wrist": (1.0, "1 deg"),
    "golfer.shoulder_offset": (0.01, "1 cm"),
}

#: The relative step of the finite differences of the URDF builder (of a field's
#: typical step): small enough for the truncation error (about step^2), large enough
#: that the URDF's 12 printed digits leave about 1e-8 of relative error.
FD_FRACTION = 1e-3
#: The step of the second differences, of a field's typical step.
FD_CURVATURE = 0.1


@dataclass(frozen=True)
class DesignField:
    """One numeric field of ``[golfer]`` or ``[club]`` (SI units of the field).

    ``lower``/``upper`` is its allowed range (``upper_rule``: the rules of golf's,
    for the club's length); ``step`` and ``label`` its typical step."""

    name: str
    unit: str
    lower: float
    upper: float
    lower_open: bool
    step: float | None
    label: str


def _fields() -> dict[str, DesignField]:
    out = {}
    for table, ranges in (("golfer", GOLFER_RANGES), ("club", CLUB_RANGES)):
        for name, r in ranges.items():
            lo, hi, unit = r[:3]
            key = f"{table}.{name}"
            step, label = STEPS[key]
            out[key] = DesignField(key, unit, float(lo), float(hi),
                                   bool(r[3]) if len(r) > 3 else False, step, label)
    return out


#: Every design field, by the name TOML and sweep files give it.
FIELDS = _fields()


def field(name: str, where: str = "--free") -> DesignField:
    """The design field ``name``, or SpecError naming the allowed ones."""
    if name not in FIELDS:
        raise SpecError(where, name, "a numeric field of [golfer] or [club] that builds the "
                        "URDF (" + ", ".join(sorted(FIELDS)) + ")")
    return FIELDS[name]


def value(golfer: GolferSpec, club: ClubSpec, name: str) -> float:
    table, key = name.split(".", 1)
    return float(getattr(golfer if table == "golfer" else club, key))


def with_values(golfer: GolferSpec, club: ClubSpec, values: dict) -> tuple[GolferSpec,
                                                                            ClubSpec]:
    """The specs with the design fields of ``values`` (``{name: value}``) replaced."""
    g = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith("golfer.")}
    c = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith("club.")}
    return dataclasses.replace(golfer, **g), dataclasses.replace(club, **c)


def typical_step(name: str, p: float) -> float:
    """The typical step of field ``name`` at value ``p``: its own, or 10 % of the value
    (of the default value at 0, an undamped shaft say, where 10 % of it is no step)."""
    f = FIELDS[name]
    if f.step is not None:
        return f.step
    return 0.1 * abs(p if p != 0 else value(GolferSpec(), ClubSpec(), name))


# ------------------------------------------------------------------- model numbers
def model_numbers(gm) -> dict[tuple, np.ndarray]:
    """Every number of the golfer model a design field can move, by key: each joint's
    placement and body (``("joint", name, "R_pl" | "p_pl" | "mass" | "com" |
    "I_c")``), each frame's placement (``("frame", name, "R" | "p")``), the shaft's
    ``("stiffness",)`` and ``("damping",)`` per DoF and the head's ``("head_mass",)``,
    ``("head_inertia",)`` and ``("face_from_com",)`` (the impact's)."""
    m = gm.model
    out = {}
    for j in range(1, m.njoints):
        name, M, Y = m.names[j], m.jointPlacements[j], m.inertias[j]
        out["joint", name, "R_pl"] = _snap(M.rotation)
        out["joint", name, "p_pl"] = _snap(M.translation)
        out["joint", name, "mass"] = np.array(float(Y.mass))
        out["joint", name, "com"] = _snap(Y.lever)
        out["joint", name, "I_c"] = _snap(Y.inertia)
    for fr in m.frames:
        out["frame", fr.name, "R"] = _snap(fr.placement.rotation)
        out["frame", fr.name, "p"] = _snap(fr.placement.translation)
    out["stiffness",] = np.asarray(gm.stiffness, float).copy()
    out["damping",] = np.asarray(gm.damping, float).copy()
    out["head_mass",] = np.array(float(gm.head_mass))
    out["head_inertia",] = np.asarray(gm.head_inertia, float).copy()
    out["face_from_com",] = np.asarray(gm.face_from_com, float).copy()
    return out


def _structure(gm) -> tuple:
    m = gm.model
    return (tuple(m.names), tuple(f.name for f in m.frames), gm.golfer_joints,
            gm.shaft_joints, gm.actuated)


@dataclass(frozen=True)
class Design:
    """Design fields as parameters of the swing problem, linearised at ``values``.

    Attributes
    ----------
    names : tuple of str
        The fields (``"club.head_mass"``, ...), in the order of the parameters.
    values : np.ndarray
        The design ``p0`` the model is built at (SI units of the fields).
    lower, upper : np.ndarray
        Bounds on the fields (equal to ``values`` to hold the design fixed).
    numbers : dict
        :func:`model_numbers` at ``p0``.
    derivatives : dict
        ``key -> d number / d field``, shape ``(*number.shape, len(names))``, for the
        numbers some field moves.
    curvatures : dict or None
        ``key -> d2 number / d field2`` (each field's own, no cross terms), same
        shapes, where the design is to be moved far (a fit); None for first order.
    """

    names: tuple
    values: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    numbers: dict = dataclasses.field(repr=False)
    derivatives: dict = dataclasses.field(repr=False)
    curvatures: dict | None = dataclasses.field(default=None, repr=False)

    @property
    def size(self) -> int:
        return len(self.names)

    @property
    def free(self) -> bool:
        return bool(np.any(self.upper > self.lower))

    def steps(self) -> np.ndarray:
        """The fields' typical steps (:data:`STEPS`)."""
        return np.array([typical_step(n, p) for n, p in zip(self.names, self.values,
                                                             strict=True)])

    def expressions(self, delta: ca.SX) -> NumberExpressions:
        """The moved numbers as expressions of ``delta = p - p0`` (SX)."""
        return NumberExpressions(self, delta)


class NumberExpressions:
    """``get(key)``: a model number as ``value + derivative @ delta`` (SX), or None
    where no field moves it (the model's number stays a constant)."""

    def __init__(self, design: Design, delta: ca.SX):
        self.design, self.delta = design, delta
        self._cache: dict = {}

    def get(self, key: tuple):
        d = self.design.derivatives.get(key)
        if d is None:
            return None
        if key not in self._cache:
            v = self.design.numbers[key]
            flat = ca.DM(v.reshape(-1, order="F")) + ca.mtimes(
                ca.DM(d.reshape(-1, d.shape[-1], order="F")), self.delta)
            c = None if self.design.curvatures is None else self.design.curvatures.get(key)
            if c is not None:
                flat = flat + 0.5 * ca.mtimes(ca.DM(c.reshape(-1, c.shape[-1], order="F")),
                                              self.delta ** 2)
            self._cache[key] = flat if v.ndim <= 1 and v.size > 1 else (
                flat[0] if v.ndim == 0 else ca.reshape(flat, *v.shape))
        return self._cache[key]

    def value(self, key: tuple, default):
        """``get(key)``, or ``default`` (a constant) where no field moves it."""
        e = self.get(key)
        return default if e is None else e


def _inside(f: DesignField, x: float) -> bool:
    """Whether ``x`` lies in the field's allowed range (its lower end open or closed,
    its upper end closed, as the specs check it)."""
    return (x > f.lower if f.lower_open else x >= f.lower) and x <= f.upper


#: Finite-difference stencils, ``(offsets in steps, weights)``: the central ones and
#: the one-sided ones of the same (second) order of accuracy, used forward or backward
#: where a central offset would leave the field's allowed range (a design on its end).
FIRST_STENCILS = {"central": ((-1, 1), (-0.5, 0.5)), "one-sided": ((0, 1, 2), (-1.5, 2.0, -0.5))}
SECOND_STENCILS = {"central": ((-1, 0, 1), (1.0, -2.0, 1.0)),
                   "one-sided": ((0, 1, 2, 3), (2.0, -5.0, 4.0, -1.0))}


def _difference(f: DesignField, p0: float, h: float, stencils: dict, order: int,
                numbers_at, base: dict) -> dict:
    """``key -> d^order number / d field^order`` at ``p0`` by steps ``h``: central, or
    one-sided toward the inside of the field's range where ``p0 +- h`` leaves it, or
    where a step crosses a bound that another field sets (the grip point's, half the
    shaft's length, moves with the length)."""
    tries = [(stencils["central"], 1.0), (stencils["one-sided"], 1.0),
             (stencils["one-sided"], -1.0)]
    tries = [(st, sign) for st, sign in tries if all(_inside(f, p0 + sign * o * h)
                                                     for o in st[0])]
    if not tries:
        raise SpecError(f.name, float(p0), f"a value {2 * h:g} {f.unit} or more inside the "
                        "field's range to one side (its differences step that far)")
    for k, ((offsets, weights), sign) in enumerate(tries):
        try:
            points = [base if o == 0 else numbers_at(f.name, p0 + sign * o * h)
                      for o in offsets]
        except SpecError:
            if k == len(tries) - 1:
                raise
            continue
        # a backward stencil flips odd derivatives
        scale = sign ** order / h ** order
        return {key: np.asarray(sum(w * at[key] for at, w in zip(points, weights, strict=True))
                                * scale) for key in base}


def build_design(golfer: GolferSpec, club: ClubSpec, names, *, lower=None, upper=None,
                 gm=None, second_order: bool = False) -> Design:
    """The :class:`Design` of ``names`` at the specs' values, its derivatives by finite
    differences of the URDF builder (:data:`FD_FRACTION` of each typical step; central,
    or one-sided of the same order where the design is on an end of a field's range)
    and, with ``second_order``, each field's second derivatives (steps of
    :data:`FD_CURVATURE` of the typical step, where the URDF's rounding leaves them
    about 1e-6 of relative error).

    Raises
    ------
    SpecError
        A field changes the model's structure (joints or frames) within the step.
    """
    from golfpin.model import load_model
    from golfpin.urdf import build_urdf

    names = tuple(names)
    for n in names:
        field(n)
    p0 = np.array([value(golfer, club, n) for n in names])
    gm = gm or load_model(text=build_urdf(golfer, club))
    base, structure = model_numbers(gm), _structure(gm)

    def numbers_at(n, x):
        x = float(x)  # a plain float in the specs and in any message
        g, c = with_values(golfer, club, {n: x})
        other = load_model(text=build_urdf(g, c))
        if _structure(other) != structure:
            raise SpecError(n, x, "a value at which the model keeps its joints and frames "
                            "(the design changes them)")
        return model_numbers(other)

    cols = {key: np.zeros((*v.shape, len(names))) for key, v in base.items()}
    curv = {key: np.zeros((*v.shape, len(names))) for key, v in base.items()}
    for k, n in enumerate(names):
        step = typical_step(n, p0[k])
        d = _difference(FIELDS[n], p0[k], FD_FRACTION * step, FIRST_STENCILS, 1, numbers_at,
                        base)
        for key in base:
            cols[key][..., k] = d[key]
        if second_order:
            d2 = _difference(FIELDS[n], p0[k], FD_CURVATURE * step, SECOND_STENCILS, 2,
                             numbers_at, base)
            for key in base:
                curv[key][..., k] = d2[key]
    scale = {key: max(1.0, float(np.max(np.abs(v)))) for key, v in base.items()}
    moved = {key: d for key, d in cols.items() if np.max(np.abs(d), initial=0.0) > 1e-9 *
             scale[key]}
    bent = None
    if second_order:
        bent = {key: c for key, c in curv.items() if key in moved
                and np.max(np.abs(c), initial=0.0) > 1e-6 * scale[key]}
    lo = p0.copy() if lower is None else np.asarray(lower, float)
    hi = p0.copy() if upper is None else np.asarray(upper, float)
    return Design(names, p0, lo, hi, base, moved, bent)
