"""URDF -> Pinocchio model of the golfer with the driver, and its named parts.

Frames (ROS REP-103, z up). World x points downrange (the target direction), z up,
y from the ball toward the golfer: a right-handed golfer stands at y > 0, faces -y,
and has the target on the left. The paper's (X downrange, Y vertical, Z
perpendicular to the stance) is (x, z, -y). The centre of stance is the origin's
x; the hip (torso pivot) is at (0, 0, hip_height).

A URDF's golfer joints are whatever it declares (any names, any number, actuated or
passive: :mod:`golfpin.urdf`). The golfer that ``golfpin model`` writes has these,
their zero and positive sense (angles in the URDF, radians):

- ``torso``: rotation about the spine axis, which is tilted 35 deg from vertical
  toward the ball. 0 = address (chest facing the ball); positive turns the chest
  toward the target (opens the body in the downswing).
- ``shoulder_plane`` (the two-DoF shoulder only, ``golfpin model --shoulder two-dof``):
  tilt of the lead arm's swing plane about the torso's lateral axis through the
  shoulder. 0 = the 70 deg plane; positive steepens it.
- ``shoulder``: lead-arm rotation about the normal of the arm's swing plane (70 deg
  from horizontal, fixed in the torso). 0 = address (arm hanging toward the ball in
  the plane); positive swings the arm toward the target, so the top of the
  backswing is negative (the paper starts at -70 deg).
- ``forearm``: rotation of the forearm and hand about the long axis of the straight
  arm (pronation/supination, or internal/external shoulder rotation). 0 = the wrist
  hinge axis is normal to the swing plane (the club cocks in the plane, the top of
  the backswing); 90 deg = address (the hinge axis points downrange, the face is
  square). Positive rolls the face closed, toward address.
- ``wrist``: ulnar/radial deviation about the hinge axis. 0 = hand in line with the
  forearm (neutral); positive uncocks the club toward the ball. The club sits at
  ``grip_angle - 90`` deg (35 - 90 = -55 deg) from the hand's long axis, so with
  the paper's -35 deg the club is perpendicular to the forearm (fully cocked).
- ``shaft{j}_leadlag`` / ``shaft{j}_droop``: bending of the shaft at its j-th joint
  (grip to tip). Lead/lag rotates about the club frame's y axis: positive moves the
  tip toward the face's square direction (lead). Droop rotates about -x: positive
  moves the tip along the club frame's +y, toward the toe side and, at address, up
  (toe-up); a drooping head (toe-down) has it negative
  (:meth:`GolferModel.head_deflection`).

Frames: ``grip`` at the grip point (the hand's CoM; z along the shaft toward the
head, x the square-face direction, y toward the toe side); ``head_com`` and
``face_centre`` with the face frame: x the outward, lofted face normal, y toward
the toe along the sole line, z = x cross y (down the face at address); ``sole``,
the sole under the face centre (the head's lowest point at a square address).
"""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from golfpin.errors import SpecError, path_kind
from golfpin.urdf import NAMESPACE
from golfpin.urdf_check import validate_urdf

#: The default golfer URDF shipped with the repository.
DEFAULT_URDF = Path(__file__).resolve().parent.parent / "models" / "golfer.urdf"

FRAMES = {"grip": "grip", "face_centre": "face_centre", "head_com": "head_com", "sole": "sole"}


@dataclass(frozen=True)
class TorqueGeneratorData:
    """Torque generator of one golfer joint, as stored in the URDF (paper Table 2);
    ``two_way``: an agonist-antagonist pair that pulls either way
    (:meth:`golfpin.dynamics.TorqueGenerator.torque`), else it pulls in the joint's
    positive sense only."""

    max_torque: float  # N m
    max_velocity: float  # rad/s
    gamma: float  # -
    rtd: float  # N m/s
    two_way: bool = False


@dataclass(frozen=True)
class EndRangeData:
    """Passive end-range moment of one golfer joint, as stored in the URDF
    (``<golfpin:end_range>``; :data:`golfpin.urdf.END_RANGE`)."""

    moment: float  # N m at each of the joint's limits
    width: float  # rad over which it grows e-fold beyond them

    def torque(self, q, lower: float, upper: float, exp=np.exp):
        """Passive moment (N m) at angle ``q`` (rad) of a joint limited to
        [``lower``, ``upper``]: ``M exp((lower - q) / w) - M exp((q - upper) / w)``
        (:attr:`golfpin.dynamics.SwingDynamics.passive_torques`; ``exp=casadi.exp``
        for symbols)."""
        return self.moment * (exp((lower - q) / self.width) - exp((q - upper) / self.width))

    def potential(self, q, lower: float, upper: float, exp=np.exp):
        """Its potential (J), ``M w (exp((lower - q) / w) + exp((q - upper) / w))``:
        :meth:`torque` is minus its derivative (the tissue stores what it resists)."""
        return self.moment * self.width * (exp((lower - q) / self.width)
                                           + exp((q - upper) / self.width))


@dataclass(frozen=True)
class StartData:
    """A golfer joint's posture, as stored in the URDF (``<golfpin:start angle= rate=
    address=/>``, degrees and rad/s there): where the downswing starts, how fast it
    moves there, and its angle at address (where the first guess ends). Radians and
    rad/s here; a joint without the element starts at rest at 0, its address 0."""

    angle: float = 0.0  # rad
    rate: float = 0.0  # rad/s
    address: float = 0.0  # rad


def _joint_axis(joint) -> tuple:
    """A joint model's type and, for a revolute joint about a general axis, the axis
    (rounded, to compare two models)."""
    axis = getattr(joint.extract(), "axis", None)  # the generic wrapper has none
    return (joint.shortname(),) + (() if axis is None else tuple(np.round(axis, 12)))


#: Largest start rate (rad/s) a ``<golfpin:start>`` may give: the swing's bound on
#: every golfer joint's rate, as for ``[swing.joints.<joint>] start_rate``.
START_RATE_LIMIT = 100.0


def _start(node, name: str, model, idx: int) -> StartData | None:
    """The ``<golfpin:start>`` of a golfer joint, checked against its limits (None if
    the joint has none)."""
    import math

    el = node.find(f"{{{NAMESPACE}}}start")
    if el is None:
        return None
    where = f"urdf joint '{name}' <golfpin:start>"
    values = {}
    for attr in ("angle", "rate", "address"):
        text = el.get(attr, "0")
        try:
            values[attr] = float(text)
        except ValueError:
            values[attr] = float("nan")
        if not math.isfinite(values[attr]):
            raise SpecError(f"{where} {attr}", text, "a finite number")
    lo = math.degrees(model.lowerPositionLimit[idx])
    hi = math.degrees(model.upperPositionLimit[idx])
    for attr in ("angle", "address"):
        if not lo - 1e-6 <= values[attr] <= hi + 1e-6:
            raise SpecError(f"{where} {attr}", values[attr],
                            f"within the joint's limits [{lo:.4g}, {hi:.4g}] deg")
    if abs(values["rate"]) > START_RATE_LIMIT:
        raise SpecError(f"{where} rate", values["rate"],
                        f"within [-{START_RATE_LIMIT:g}, {START_RATE_LIMIT:g}] rad/s")
    return StartData(math.radians(values["angle"]), values["rate"],
                     math.radians(values["address"]))


@dataclass(frozen=True, eq=False)
class GolferModel:
    """The Pinocchio model of a golfer URDF with golfpin's named parts.

    Attributes
    ----------
    model : pinocchio.Model
        Gravity (0, 0, -9.81) m/s^2; every joint is a 1-DoF revolute, nq == nv.
    urdf_path : Path or None
        Where the URDF was read from (None for a string).
    urdf_text : str
        The URDF text.
    urdf_sha256 : str
        Hash of the URDF text: identifies the model (caches, results).
    golfer_joints, shaft_joints : tuple of str
        Joint names in chain order: the golfer's (every moving joint without a
        ``<golfpin:spring>``, before the shaft's), the shaft's from grip to tip.
    golfer_v_idx, shaft_v_idx : np.ndarray
        Indices of those joints into q (== into v).
    actuated : tuple of str
        The golfer joints with a ``<golfpin:torque_generator>``, in chain order; the
        others are passive (their limits, damping and end ranges act, no torque).
    actuated_v_idx : np.ndarray
        Their indices into q.
    starts : dict
        ``golfer joint -> StartData``: the start of the downswing and the address
        posture (``<golfpin:start>``; for a URDF written before the element existed,
        its ``<golfpin:spec>``'s postures).
    unstarted : tuple of str
        Golfer joints with neither: they start at rest at 0 (a notice says so).
    stiffness, damping : np.ndarray
        Per-DoF spring stiffness (N m/rad) and damping (N m s/rad), zero on the
        golfer's joints.
    generators : dict
        ``joint name -> TorqueGeneratorData`` for the actuated golfer joints.
    end_range : dict
        ``joint name -> EndRangeData`` for the golfer joints whose range of motion
        ends in a passive moment; the others have hard limits.
    frames : dict
        ``"grip" | "face_centre" | "head_com" -> frame name``.
    """

    model: pin.Model
    urdf_path: Path | None
    urdf_text: str
    urdf_sha256: str
    golfer_joints: tuple[str, ...]
    shaft_joints: tuple[str, ...]
    golfer_v_idx: np.ndarray
    shaft_v_idx: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    generators: dict = field(default_factory=dict)
    end_range: dict = field(default_factory=dict)
    actuated: tuple[str, ...] = ()
    actuated_v_idx: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    starts: dict = field(default_factory=dict)
    unstarted: tuple = ()
    frames: dict = field(default_factory=lambda: dict(FRAMES))
    head_mass: float = 0.0
    head_inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    face_from_com: np.ndarray = field(default_factory=lambda: np.zeros(3))

    # head_mass (kg), head_inertia (kg m^2, about the CoM in the face frame) and
    # face_from_com (m, face frame) are read from the URDF's head_com link and the
    # face_fixed joint: the rigid head for the impact model.

    @property
    def nq(self) -> int:
        return self.model.nq

    def frame_id(self, key: str) -> int:
        """Pinocchio frame id of ``"grip"``, ``"face_centre"`` or ``"head_com"``."""
        return self.model.getFrameId(self.frames[key])

    def end_range_joints(self) -> list[tuple[str, int, EndRangeData, float, float]]:
        """``(name, index into q, EndRangeData, lower, upper)`` for each golfer joint
        with a passive end range, its limits (rad) read from the URDF."""
        m = self.model
        return [(name, i, self.end_range[name], float(m.lowerPositionLimit[i]),
                 float(m.upperPositionLimit[i]))
                for name, i in zip(self.golfer_joints, self.golfer_v_idx.tolist(), strict=True)
                if name in self.end_range]

    def values(self) -> dict:
        """The physical values the solve uses, as read from the URDF (SI; angles in
        degrees): golfer joint limits and torque generators, shaft stiffness and
        damping, the head's mass."""
        m = self.model
        joints = {}
        for k, name in enumerate(self.golfer_joints):
            i = int(self.golfer_v_idx[k])
            gen = self.generators.get(name)
            joints[name] = {
                "range_deg": [float(np.degrees(m.lowerPositionLimit[i])),
                              float(np.degrees(m.upperPositionLimit[i]))],
                **({} if gen is None else {
                    "max_torque": gen.max_torque, "max_velocity": gen.max_velocity,
                    "gamma": gen.gamma, "rtd": gen.rtd}),
                **({} if name not in self.end_range else {
                    "end_range_moment": self.end_range[name].moment,
                    "end_range_width_deg": float(np.degrees(self.end_range[name].width))})}
        shaft = {name: {"stiffness": float(self.stiffness[i]), "damping": float(self.damping[i])}
                 for name, i in zip(self.shaft_joints, self.shaft_v_idx.tolist(), strict=True)}
        return {"joints": joints, "shaft": shaft, "head_mass": float(self.head_mass),
                "total_mass": float(sum(inert.mass for inert in m.inertias))}

    def stale_spec(self, rtol: float = 1e-9) -> list[str]:
        """Where this URDF's physics disagrees with the ``<golfpin:spec>`` it carries.

        The URDF is the model; the stored spec is provenance. A user who edits the
        URDF (a joint limit, a spring, a mass) makes the spec stale: this rebuilds the
        URDF from the spec and lists every value that differs (body masses and
        inertias, joint placements and limits, springs, dampers, generators). Empty
        when they agree or the URDF carries no spec.
        """
        from golfpin.urdf import build_urdf, specs_from_urdf

        parsed = specs_from_urdf(self.urdf_text)
        if parsed is None:
            return []
        ref = load_model(text=build_urdf(*parsed))
        a, b = self.model, ref.model
        if [a.names[j] for j in range(a.njoints)] != [b.names[j] for j in range(b.njoints)]:
            return ["joint names or order"]

        def close(x, y):
            return np.allclose(x, y, rtol=rtol, atol=1e-12)

        out = []
        for j in range(1, a.njoints):
            name, i = a.names[j], a.joints[j].idx_v
            if not close(a.inertias[j].toDynamicParameters(), b.inertias[j].toDynamicParameters()):
                out.append(f"body of joint '{name}' (mass, CoM or inertia)")
            if not close(a.jointPlacements[j].homogeneous, b.jointPlacements[j].homogeneous):
                out.append(f"joint '{name}' origin")
            if _joint_axis(a.joints[j]) != _joint_axis(b.joints[j]):
                out.append(f"joint '{name}' type or axis")
            if not (close(a.lowerPositionLimit[i], b.lowerPositionLimit[i])
                    and close(a.upperPositionLimit[i], b.upperPositionLimit[i])):
                out.append(f"joint '{name}' limits")
            if not (close(self.stiffness[i], ref.stiffness[i])
                    and close(self.damping[i], ref.damping[i])):
                out.append(f"joint '{name}' spring or damper")
            if self.generators.get(name) != ref.generators.get(name):
                out.append(f"joint '{name}' torque generator")
            if name in self.starts and self.starts[name] != ref.starts.get(name):
                out.append(f"joint '{name}' start posture")
            mine, theirs = self.end_range.get(name), ref.end_range.get(name)
            if (mine is None) != (theirs is None) or (
                    mine is not None and not close([mine.moment, mine.width],
                                                   [theirs.moment, theirs.width])):
                out.append(f"joint '{name}' end-range moment")
        if not (close(self.head_mass, ref.head_mass) and close(self.head_inertia, ref.head_inertia)
                and close(self.face_from_com, ref.face_from_com)):
            out.append("head (mass, inertia or face centre)")
        theirs = {f.name: f for f in b.frames}
        for f in a.frames:  # the links, fixed ones included: face, sole, grip, ...
            if f.type != pin.FrameType.BODY:
                continue
            g = theirs.get(f.name)
            if g is None or f.parentJoint != g.parentJoint or not close(
                    f.placement.homogeneous, g.placement.homogeneous):
                out.append(f"frame '{f.name}' placement")
        return out

    def head_deflection(self, q) -> np.ndarray:
        """The shaft's bending: where the head's centre of mass lies off the
        straight-shaft line through the grip, in the grip frame (m).

        The head CoM expressed in the grip frame, minus the same with every shaft
        joint at zero (a straight shaft), in the sign conventions of shaft-capture
        systems and measured drivers (e.g. MacKenzie & Boucher 2017; Gears):

        - column 0, **lead** (+) / lag (-): along the grip's x, the square face's
          direction (toward the target at impact);
        - column 1, **toe-down** (+) / toe-up (-): along the grip's -y, the direction
          perpendicular to the shaft, in the plane of the shaft and the sole line,
          that points toward the ground at address (a drooping head; the grip's +y
          points toward the toe side and up);
        - column 2, along the shaft (+ toward the head).

        Parameters
        ----------
        q : np.ndarray
            Configurations, ``(nq,)`` or ``(n, nq)`` (rad).

        Returns
        -------
        np.ndarray
            ``(n, 3)`` (m).
        """
        q = np.atleast_2d(np.asarray(q, float))
        model, data = self.model, self.model.createData()
        g, h = self.frame_id("grip"), self.frame_id("head_com")

        def in_grip(qi):
            pin.framesForwardKinematics(model, data, qi)
            return (data.oMf[g].inverse() * data.oMf[h]).translation.copy()

        out = np.empty((len(q), 3))
        for i, qi in enumerate(q):
            straight = qi.copy()
            straight[self.shaft_v_idx] = 0.0
            out[i] = in_grip(qi) - in_grip(straight)
        out[:, 1] *= -1.0  # toe-down positive
        return out

    def q_from_angles(self, golfer_angles, shaft=None) -> np.ndarray:
        """Configuration from the golfer joints' angles (rad, chain order) and optional
        shaft angles."""
        q = np.zeros(self.model.nq)
        q[self.golfer_v_idx] = golfer_angles
        if shaft is not None:
            q[self.shaft_v_idx] = shaft
        return q


def _fill_starts(starts: dict, text: str, model) -> tuple:
    """Give the golfer joints without a ``<golfpin:start>`` the postures of the URDF's
    ``<golfpin:spec>`` (a URDF golfpin wrote before the element existed: the spec's
    start and address, by joint name); returns the joints left without one (at rest
    at 0)."""
    import math

    missing = [n for n, st in starts.items() if st is None]
    if not missing:
        return ()
    from golfpin.errors import GolfpinError
    from golfpin.urdf import specs_from_urdf

    try:
        specs = specs_from_urdf(text)
    except GolfpinError:
        specs = None
    top = specs[0].start_posture() if specs else {}
    address = specs[0].address_posture() if specs else {}
    left = []
    for name in missing:
        i = model.joints[model.getJointId(name)].idx_q
        lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
        angle, rate = top.get(name, (math.nan, 0.0))
        if lo - 1e-9 <= math.radians(angle) <= hi + 1e-9:
            starts[name] = StartData(math.radians(angle), rate,
                                     math.radians(address.get(name, 0.0)))
        else:  # no spec, or its posture outside this URDF's limits: at rest at 0
            starts[name] = StartData(0.0, 0.0, math.radians(address.get(name, 0.0)))
            left.append(name)
    return tuple(left)


def load_model(urdf: str | Path | None = None, *, text: str | None = None) -> GolferModel:
    """Load a golfpin URDF (default ``models/golfer.urdf``) into a :class:`GolferModel`.

    Raises
    ------
    SpecError
        If the file is missing or malformed, lacks one of the golfer joints or the
        named frames, or a shaft joint lacks its spring.
    """
    path = None
    if text is None and urdf is None and not DEFAULT_URDF.is_file():
        # installed without the repository's models/: the default URDF is, byte for
        # byte, what the default specs generate (tests/test_urdf_model.py)
        from golfpin.urdf import build_urdf

        text = build_urdf()
    elif text is None:
        path = Path(urdf) if urdf is not None else DEFAULT_URDF
        kind = path_kind(path)
        if kind is not None:
            raise SpecError("urdf", str(path), f"a URDF file (it is {kind})")
        if not path.is_file():
            raise SpecError("urdf", str(path), "an existing URDF file")
        try:
            text = path.read_bytes().decode("utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise SpecError("urdf", str(path), f"a readable UTF-8 URDF file ({exc})") from None
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise SpecError("urdf", str(path or "<text>"), f"well-formed XML ({exc})") from None
    validate_urdf(root, path.parent if path is not None else None, namespace=NAMESPACE)
    try:
        model = pin.buildModelFromXML(text)
    except (RuntimeError, ValueError) as exc:
        raise SpecError("urdf", str(path or "<text>"), f"a URDF Pinocchio can read ({exc})") \
            from None
    model.gravity.linear = np.array([0.0, 0.0, -9.81])

    xml_joints = {j.get("name"): j for j in root.findall("joint")}
    for key, frame in FRAMES.items():
        if not model.existFrame(frame):
            raise SpecError(f"urdf frame '{key}'", "missing", f"a link named '{frame}'")
    for jid in range(1, model.njoints):
        if model.joints[jid].nq != 1 or model.joints[jid].nv != 1:
            raise SpecError(f"urdf joint '{model.names[jid]}'", model.joints[jid].shortname(),
                            "a 1-DoF revolute joint")

    # the moving joints, in chain order: the golfer's (no spring), then the shaft's
    stiffness = np.zeros(model.nv)
    damping = np.zeros(model.nv)
    golfer, shaft = [], []
    generators, end_range, starts = {}, {}, {}
    for jid in range(1, model.njoints):
        name = model.names[jid]
        idx = model.joints[jid].idx_v
        node = xml_joints[name]
        spring = node.find(f"{{{NAMESPACE}}}spring")
        if spring is None:
            if shaft:
                raise SpecError(f"urdf joint '{name}'", f"after the shaft joint '{shaft[-1]}'",
                                "a golfer joint before the shaft's on the chain to the face "
                                "(a shaft joint has a <golfpin:spring>)")
            golfer.append(name)
            gen = node.find(f"{{{NAMESPACE}}}torque_generator")
            if gen is not None:
                generators[name] = TorqueGeneratorData(
                    *(float(gen.get(a)) for a in ("max_torque", "max_velocity", "gamma", "rtd")),
                    two_way=gen.get("two_way", "false") == "true")
            passive = node.find(f"{{{NAMESPACE}}}end_range")
            if passive is not None:
                end_range[name] = EndRangeData(float(passive.get("moment")),
                                               float(passive.get("width")))
            starts[name] = _start(node, name, model, idx)
            continue
        k = float(spring.get("stiffness"))
        if not k > 0:
            raise SpecError(f"urdf joint '{name}' stiffness", k, "> 0 N m/rad")
        stiffness[idx] = k
        dyn = node.find("dynamics")
        damping[idx] = float(dyn.get("damping", 0.0)) if dyn is not None else 0.0
        shaft.append(name)
    unstarted = _fill_starts(starts, text, model)
    if not generators:
        raise SpecError("urdf golfer joints", ", ".join(golfer) or "none",
                        "at least one joint with a <golfpin:torque_generator> (an actuated "
                        "joint): nothing would swing the club")

    head = root.find("link[@name='head_com']/inertial")
    if head is None:
        raise SpecError("urdf link 'head_com'", "no inertial", "the head's mass and inertia")
    head_mass = float(head.find("mass").get("value"))
    ii = {k: float(v) for k, v in head.find("inertia").attrib.items()}
    head_inertia = np.array([[ii["ixx"], ii["ixy"], ii["ixz"]],
                             [ii["ixy"], ii["iyy"], ii["iyz"]],
                             [ii["ixz"], ii["iyz"], ii["izz"]]])
    com_origin = np.array([float(x) for x in head.find("origin").get("xyz").split()])
    face_joint = xml_joints.get("face_fixed")
    if face_joint is None:
        raise SpecError("urdf joint 'face_fixed'", "missing", "the face centre on the head")
    face_xyz = np.array([float(x) for x in face_joint.find("origin").get("xyz").split()])

    def idx(names):
        return np.array([model.joints[model.getJointId(n)].idx_v for n in names], dtype=int)

    actuated = tuple(n for n in golfer if n in generators)
    return GolferModel(
        model=model,
        urdf_path=path,
        urdf_text=text,
        urdf_sha256=hashlib.sha256(text.encode()).hexdigest(),
        golfer_joints=tuple(golfer),
        shaft_joints=tuple(shaft),
        golfer_v_idx=idx(golfer),
        shaft_v_idx=idx(shaft),
        actuated=actuated,
        actuated_v_idx=idx(actuated),
        starts=starts,
        unstarted=unstarted,
        stiffness=stiffness,
        damping=damping,
        generators=generators,
        end_range=end_range,
        head_mass=head_mass,
        head_inertia=head_inertia,
        face_from_com=face_xyz - com_origin,
    )
