"""SwingResult: everything a solved (or failed) swing produced, saved and loaded.

A result is the seam between solving and looking: replay and figures read only a
saved result and never re-solve. On disk it is two files in one directory:

- ``result.npz``: the arrays (trajectories on the collocation grid and on a dense
  uniform grid, the ball's flight);
- ``result.json``: metrics, solver statistics, mesh history, specs, the URDF text
  and its SHA-256, the golfpin version, and the array names with their shapes.

The pair is committed as one unit (:func:`golfpin.io.commit_files`): a run killed
at any moment while saving leaves the old pair or the new one, never one of each,
and no temporary file once the directory is read again. ``result.json`` carries a
SHA-256 of the arrays and one of its own whole record (metrics, solver status,
specs, everything), so ``load`` refuses an edited, truncated or mismatched pair
with a :class:`ResultError` naming the file, as it does for a missing one.

A result whose solve failed, whose mesh did not converge, or that was interrupted
is still saved (it is the last iterate); :attr:`SwingResult.failure` says why in
one line, and every command that shows a result shows that line with it.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from golfpin import __version__
from golfpin.errors import GolfpinError, path_kind
from golfpin.io import commit_files, recover

#: Arrays a result carries (name -> description with units). Shapes: n dense
#: samples of the swing, k collocation points, m samples of the flight.
ARRAYS = {
    "t": "dense swing time from the start of the downswing (s), (n,)",
    "q": "joint angles on the dense grid (rad), (n, nq)",
    "v": "joint rates on the dense grid (rad/s), (n, nv)",
    "tau_pre": "activation torques T_pre of the actuated joints (N m), (n, n_actuated)",
    "tau_net": "Hill-scaled generator torques (N m), (n, n_actuated); the passive "
               "end-range moments are not in it (tau_passive, metrics.end_range)",
    "tau_passive": "passive end-range moments on the golfer joints (N m), (n, n_golfer): "
                   "zero where a joint has none and on every joint with joint_limits = "
                   "'hard'",
    "t_colloc": "collocation-grid times of the swing (s), (k,)",
    "x_colloc": "swing states on the collocation grid, (k, nx)",
    "u_colloc": "swing controls on the collocation grid: activation rates (N m/s), then "
                "for the implicit form the joint accelerations (rad/s^2), "
                "(k, n_actuated [+ nv])",
    "ball_t": "flight time from impact (s), (m,)",
    "ball_pos": "ball centre in the world frame (m), (m, 3)",
    "ball_vel": "ball velocity (m/s), (m, 3)",
    "ball_spin": "ball angular velocity (rad/s), (m, 3)",
}


class ResultError(GolfpinError):
    """A result directory is missing, corrupt, or does not fit the model given."""


@dataclass
class SwingResult:
    """A solved swing.

    Attributes
    ----------
    arrays : dict of str -> np.ndarray
        See :data:`ARRAYS`.
    joint_names : list of str
        Names of the configuration entries (columns of ``q`` and ``v``).
    golfer_joints : list of str
        The golfer's joints (columns of ``tau_passive``), in chain order.
    actuated : list of str
        The joints with a torque generator (columns of ``tau_pre`` and ``tau_net``).
    sensitivities : dict
        Design sensitivities of the optimum, ``field -> {output: derivative, ...}``
        (:func:`golfpin.sensitivity.design_sensitivities`); empty if not computed.
    metrics : dict
        Launch and swing metrics, SI units, angles in degrees (``clubhead_speed``,
        ``ball_speed``, ``carry``, ...).
    solver : dict
        ``success``, ``status``, ``iterations``, ``wall_time`` and more.
    mesh_history : list of dict
        One entry per mesh iteration.
    specs : dict
        Golfer, club and swing configuration that produced the result.
    urdf_text : str
        The URDF the swing was solved on (replays use its visuals).
    checks : dict
        Independent checks, e.g. the re-simulation error at impact.
    """

    arrays: dict = field(default_factory=dict)
    joint_names: list = field(default_factory=list)
    golfer_joints: list = field(default_factory=list)
    actuated: list = field(default_factory=list)
    sensitivities: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)
    solver: dict = field(default_factory=dict)
    mesh_history: list = field(default_factory=list)
    specs: dict = field(default_factory=dict)
    urdf_text: str = ""
    checks: dict = field(default_factory=dict)
    version: str = __version__

    def __getattr__(self, name):
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(name)

    @property
    def urdf_sha256(self) -> str:
        return hashlib.sha256(self.urdf_text.encode()).hexdigest()

    @property
    def success(self) -> bool:
        return bool(self.solver.get("success", False))

    @property
    def failure(self) -> str | None:
        """Why this result is not a converged optimum, in one line; None if it is.

        A result fails when Ipopt did not solve the NLP (the status says how,
        ``interrupted`` after Ctrl-C) or the mesh did not reach its tolerance, unless
        the refinement stopped at the user's own limit (``refinement`` is
        ``"limit_requested"``, e.g. ``max_iterations = 0``: :attr:`refined_by_request`).
        """
        s = self.solver
        if not s:
            return None  # not a solve (a posture, a forward simulation)
        if not s.get("success", False):
            reason = f"{s.get('status', 'unknown status')}"
            message = s.get("message")
            return f"{reason}: {message}" if message and message != reason else reason
        if "mesh_converged" in s and not s["mesh_converged"] and not self.refined_by_request:
            why = ("interrupted before the mesh converged"
                   if s.get("refinement") == "interrupted" else "the mesh did not converge")
            return f"{why} (max error {s.get('max_error', float('nan')):.1e})"
        if self.resimulation_failed:
            res = self.checks["resimulation"]
            return (f"the optimum does not re-simulate: the integrated swing puts the face "
                    f"{res['impact_position_error_mm']:.3g} mm from the collocated impact, "
                    f"more than the ball's radius ({res['limit_mm']:.3g} mm); the mesh is too "
                    f"coarse for this swing (max error {s.get('max_error', float('nan')):.1e})")
        return None

    @property
    def resimulation_failed(self) -> bool:
        """True if the optimal torques, integrated with numeric dynamics, miss the
        collocated impact by more than the check's limit (the ball's radius)."""
        res = (self.checks or {}).get("resimulation", {})
        gap, limit = res.get("impact_position_error_mm"), res.get("limit_mm")
        return isinstance(gap, (int, float)) and isinstance(limit, (int, float)) and \
            not gap <= limit

    @property
    def refined_by_request(self) -> bool:
        """True if the mesh stopped short of its tolerance at the user's own refinement
        limit (``[swing.refinement] max_iterations``): a result, not a failure."""
        return self.solver.get("refinement") == "limit_requested"

    def check_arrays(self, nq: int, extra: dict | None = None) -> None:
        """Raise ResultError unless ``t`` is finite and increasing and ``q`` holds a
        finite row of ``nq`` coordinates for each sample; ``extra`` names more arrays
        and their columns (``{"v": nq, "tau_pre": 4}``), checked alike."""
        for name in ("t", "q", *(extra or {})):
            if name not in self.arrays:
                raise ResultError(f"the result has no '{name}' array")
        t = np.asarray(self.arrays["t"], dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) \
                or not np.all(np.diff(t) > 0):
            raise ResultError("result array 't' must be finite and increasing with at least "
                              "2 samples")
        for name, cols in {"q": nq, **(extra or {})}.items():
            a = np.asarray(self.arrays[name], dtype=float)
            if a.shape != (t.size, cols):
                raise ResultError(f"result array '{name}' has shape {a.shape}, expected "
                                  f"({t.size}, {cols}) for this model")
            if not np.all(np.isfinite(a)):
                raise ResultError(f"result array '{name}' has non-finite values")

    def check_urdf(self, urdf_text: str) -> None:
        """Raise ResultError if ``urdf_text`` is not the URDF this result was solved on."""
        if hashlib.sha256(urdf_text.encode()).hexdigest() != self.urdf_sha256:
            raise ResultError("the result was solved on another URDF "
                              f"(result {self.urdf_sha256[:12]}, given "
                              f"{hashlib.sha256(urdf_text.encode()).hexdigest()[:12]})")

    # ------------------------------------------------------------------ I/O
    def record(self) -> dict:
        """The JSON record of this result, with its two checksums."""
        arrays = {k: np.asarray(v) for k, v in self.arrays.items()}
        meta = _jsonable({
            "golfpin_version": self.version,
            "metrics": self.metrics,
            "solver": self.solver,
            "mesh_history": self.mesh_history,
            "checks": self.checks,
            "specs": self.specs,
            "joint_names": list(self.joint_names),
            "golfer_joints": list(self.golfer_joints),
            "actuated": list(self.actuated),
            "sensitivities": self.sensitivities,
            "urdf_sha256": self.urdf_sha256,
            "urdf_text": self.urdf_text,
            "arrays": {k: {"shape": list(v.shape), "dtype": str(v.dtype)}
                       for k, v in arrays.items()},
            "arrays_sha256": _arrays_digest(arrays),
        })
        meta["record_sha256"] = _record_digest(meta)
        return meta

    def save(self, directory: str | Path, files: dict[str, bytes | str] | None = None) -> Path:
        """Write ``result.npz`` and ``result.json`` into ``directory`` (created) as one unit.

        ``files`` (``file name -> bytes or text``, e.g. a fit's ``fitted.urdf``) are
        written in the same unit: whatever fails, and after a kill at any moment,
        readers see every old file or every new one. They move into place before the
        pair, and ``result.json`` last.

        Other files in ``directory`` (figures, a replay) are left alone; an earlier
        pair there is replaced (``golfpin optimize`` refuses that without ``--force``).

        Raises
        ------
        OSError, golfpin.io.CommittedError
            As :func:`golfpin.io.commit_files`: nothing written (a full disk, a file in
            the way that cannot be replaced), or committed and completed by the next
            read.
        """
        unknown = sorted(set(self.arrays) - set(ARRAYS))
        if unknown:
            raise ResultError(f"unknown result array '{unknown[0]}'")
        extra = dict(files or {})
        for name in extra:
            if name in ("result.npz", "result.json") or name.startswith(".") or \
                    Path(name).name != name:
                raise ResultError(f"'{name}' cannot be saved with a result: a file name "
                                  "of its directory, other than result.npz and result.json")
        arrays = {k: np.asarray(v) for k, v in self.arrays.items()}
        buffer = io.BytesIO()
        np.savez(buffer, **arrays)
        text = json.dumps(self.record(), indent=1, sort_keys=True)
        group = {**extra, "result.npz": buffer.getvalue(), "result.json": text}
        return commit_files(directory, group)

    @classmethod
    def load(cls, directory: str | Path) -> SwingResult:
        """Read a result written by :meth:`save`, bit for bit.

        Raises
        ------
        ResultError
            A missing, unreadable, corrupt or edited file, or a pair from two runs.
        """
        d = Path(directory)
        if d.exists() and not d.is_dir():
            raise ResultError(f"{d} is not a result directory (it is a file)")
        recover(d)
        jpath, npath = d / "result.json", d / "result.npz"
        for p in (jpath, npath):
            kind = path_kind(p)
            if kind is not None:
                raise ResultError(f"{p} is not a result file (it is {kind})")
            if not p.is_file():
                raise ResultError(f"no result at {d}: {p.name} is missing")
        try:
            meta = json.loads(jpath.read_bytes().decode("utf-8"), parse_constant=_no_constant)
        except (json.JSONDecodeError, UnicodeDecodeError, ValueError) as exc:
            raise ResultError(f"{jpath} is corrupt: {exc}") from None
        except OSError as exc:
            raise ResultError(f"cannot read {jpath}: {exc.strerror}") from None
        _check_record(meta, jpath)
        try:
            with open(npath, "rb") as fh:  # an .npz is a zip archive; else numpy reads
                # the file as a pickle and suggests loading it unsafely
                if fh.read(4) != b"PK\x03\x04":
                    raise ValueError("not a NumPy .npz archive (a zip file)")
            with np.load(npath, allow_pickle=False) as npz:
                arrays = {k: npz[k] for k in npz.files}
        except (ValueError, zipfile.BadZipFile, EOFError) as exc:
            raise ResultError(f"{npath} is corrupt: {exc}") from None
        except OSError as exc:
            raise ResultError(f"cannot read {npath}: {exc.strerror or exc}") from None
        if _arrays_digest(arrays) != meta.get("arrays_sha256"):
            raise ResultError(f"{npath} does not belong to {jpath} (array checksum differs)")
        text = meta["urdf_text"]
        if hashlib.sha256(text.encode()).hexdigest() != meta.get("urdf_sha256"):
            raise ResultError(f"{jpath} is corrupt: its URDF text does not match its hash")
        golfer, actuated = meta.get("golfer_joints"), meta.get("actuated")
        if golfer is None or actuated is None:  # written before the record named them
            golfer, actuated = _joints_of(text)
        return cls(arrays=arrays, joint_names=meta["joint_names"],
                   golfer_joints=golfer, actuated=actuated,
                   sensitivities=meta.get("sensitivities", {}),
                   metrics=meta["metrics"], solver=meta["solver"],
                   mesh_history=meta["mesh_history"], specs=meta["specs"],
                   urdf_text=text, checks=meta["checks"],
                   version=meta.get("golfpin_version", "unknown"))


#: Fields of result.json and their JSON types.
_RECORD_TYPES = {"metrics": dict, "solver": dict, "mesh_history": list, "checks": dict,
                 "specs": dict, "joint_names": list, "urdf_text": str,
                 "arrays_sha256": str, "record_sha256": str}


#: Fields of result.json that a record may lack (written before they existed).
_OPTIONAL_TYPES = {"golfer_joints": list, "actuated": list, "sensitivities": dict}


def _joints_of(urdf_text: str) -> tuple[list, list]:
    """The golfer and actuated joints of a result's URDF."""
    from golfpin.errors import GolfpinError
    from golfpin.model import load_model

    try:
        gm = load_model(text=urdf_text)
    except GolfpinError as exc:
        raise ResultError(f"the result's URDF does not load: {exc}") from None
    return list(gm.golfer_joints), list(gm.actuated)


def _no_constant(name: str):
    """JSON's NaN and Infinity are not golfpin's: a result holds finite numbers."""
    raise ValueError(f"a non-finite number ({name}) in the record")


def _check_record(meta, path: Path) -> None:
    """Raise ResultError naming the first field of ``meta`` that is missing or wrong."""
    if not isinstance(meta, dict):
        raise ResultError(f"{path} is corrupt: a JSON object expected, got {type(meta).__name__}")
    for key, kind in _RECORD_TYPES.items():
        if key not in meta:
            raise ResultError(f"{path} is corrupt: field '{key}' is missing")
        if not isinstance(meta[key], kind):
            raise ResultError(f"{path} is corrupt: field '{key}' must be a JSON "
                              f"{'object' if kind is dict else kind.__name__}")
    for key, kind in _OPTIONAL_TYPES.items():
        if key in meta and not isinstance(meta[key], kind):
            raise ResultError(f"{path} is corrupt: field '{key}' must be a JSON "
                              f"{'object' if kind is dict else kind.__name__}")
    body = {k: v for k, v in meta.items() if k != "record_sha256"}
    if _record_digest(body) != meta["record_sha256"]:
        raise ResultError(f"{path} was edited or is corrupt: its record checksum differs "
                          "(record_sha256)")


def _arrays_digest(arrays: dict) -> str:
    digest = hashlib.sha256()
    for k in sorted(arrays):
        digest.update(k.encode())
        digest.update(np.ascontiguousarray(arrays[k]).tobytes())
    return digest.hexdigest()


def _record_digest(meta: dict) -> str:
    """SHA-256 of the canonical JSON of ``meta`` (sorted keys, no spaces)."""
    canonical = json.dumps(meta, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(canonical.encode()).hexdigest()


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        obj = obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None  # JSON has no NaN or infinity
    return obj
