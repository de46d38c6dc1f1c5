"""BVH (Biovision Hierarchy) reader: a joint's world pose by forward kinematics.

A BVH file has a ``HIERARCHY`` section (a tree of joints, each with an ``OFFSET`` from its parent
and a list of ``CHANNELS``) and a ``MOTION`` section (``Frames:``, ``Frame Time:`` and one line of
channel values per frame, in the order the channels were declared over the whole tree).

Forward kinematics, for every joint j with parent p, over all frames at once::

    R_j = R_p  R_local,j            (world rotation)
    x_j = x_p + R_p t_local,j       (world position)

``t_local = OFFSET + (Xposition, Yposition, Zposition)`` (the position channels, when the joint
has them; the root's OFFSET is normally zero) and ``R_local`` is the product of the elementary
rotations in the order the CHANNELS list them: ``Zrotation Yrotation Xrotation`` means
``R_local = Rz(a) Ry(b) Rx(c)``, i.e. intrinsic z-y'-x'' Euler angles in degrees
(``scipy.spatial.transform.Rotation.from_euler("ZYX", ...)``; upper case = intrinsic). Each joint
keeps its own order. This is the convention of the Biovision format as documented by
M. Meredith and S. Maddock, "Motion capture file formats explained" (Univ. Sheffield, 2001).

Units: BVH has no unit field. Without ``scale`` the reader infers it from the rest-pose height
of the skeleton (the largest extent of all joints and end sites with zero channels), picking the
unit among metres, centimetres, millimetres, inches and CMU units that makes it closest to a
person's height (1.7 m). CMU units (the CMU Graphics Lab database, and the BVH conversions of it)
are ``0.0254 / 0.45 = 0.056444`` m (inches / 0.45; the same constant as dm_control's
``suite/utils/parse_amc.py``). Axes are kept as the file has them (CMU: y up); the capture frame is
right-handed already.

No library is used: ``bvh`` (PyPI, last release 2017) only tokenizes, and the others pull in
rendering or GLM dependencies; this parser is small and is checked against an independent
per-frame 4x4-matrix computation in ``tests/ingest/test_bvh.py``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from stages.errors import InputError
from stages.ingest._raw import PoseRecording

__all__ = ["UNIT_SCALES", "BvhSkeleton", "parse_bvh", "read_bvh", "sniff_bvh"]

#: Metres per file unit for the units the reader can infer.
UNIT_SCALES: dict[str, float] = {
    "m": 1.0,
    "cm": 0.01,
    "mm": 0.001,
    "in": 0.0254,
    "cmu": 0.0254 / 0.45,
}
_PERSON_HEIGHT_M = 1.7
_POSITION = ("Xposition", "Yposition", "Zposition")
_ROTATION = ("Xrotation", "Yrotation", "Zrotation")


@dataclass
class BvhSkeleton:
    """A parsed BVH file (in file units).

    Attributes
    ----------
    names : list of str
        Joint names in file order (parents before children).
    parents : list of int
        Parent index of each joint, -1 for the root.
    offsets : ndarray, shape (J, 3)
    channels : list of list of str
        Channel names of each joint, in file order.
    first_channel : list of int
        Column of each joint's first channel in ``motion``.
    end_sites : list of tuple of (int, ndarray)
        (parent joint index, offset) of every ``End Site``.
    frame_time : float
        Seconds per frame.
    motion : ndarray, shape (T, C)
        Channel values per frame.
    warnings : list of str
    """

    names: list[str] = field(default_factory=list)
    parents: list[int] = field(default_factory=list)
    offsets: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    channels: list[list[str]] = field(default_factory=list)
    first_channel: list[int] = field(default_factory=list)
    end_sites: list[tuple[int, np.ndarray]] = field(default_factory=list)
    frame_time: float = 0.0
    motion: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    warnings: list[str] = field(default_factory=list)

    @property
    def n_channels(self) -> int:
        """Total number of channels C."""
        return sum(len(c) for c in self.channels)


def sniff_bvh(head: bytes) -> bool:
    """True when ``head`` (the first bytes of a file) looks like a BVH file."""
    text = head.lstrip(b"\xef\xbb\xbf").lstrip()
    return text[:9].upper() == b"HIERARCHY"


class _Tokens:
    """Whitespace tokens of the HIERARCHY section with line numbers for errors."""

    def __init__(self, lines: list[str], path: str) -> None:
        self.items = [(tok, i + 1) for i, line in enumerate(lines) for tok in line.split()]
        self.pos = 0
        self.path = path

    def next(self, what: str) -> tuple[str, int]:
        if self.pos >= len(self.items):
            raise InputError(self.path, f"file ends inside HIERARCHY (expected {what})")
        item = self.items[self.pos]
        self.pos += 1
        return item

    def expect(self, word: str) -> int:
        tok, line = self.next(word)
        if tok != word:
            raise InputError(self.path, f"line {line}: expected {word!r}, found {tok!r}")
        return line

    def number(self, what: str) -> float:
        tok, line = self.next(what)
        try:
            value = float(tok)
        except ValueError:
            raise InputError(self.path, f"line {line}: {what} {tok!r} is not a number") from None
        if not np.isfinite(value):
            raise InputError(self.path, f"line {line}: {what} {tok!r} is not finite")
        return value


def _parse_joint(tok: _Tokens, sk: BvhSkeleton, name: str, parent: int, offsets: list) -> None:
    path = tok.path
    if name in sk.names:
        raise InputError(path, f"joint {name!r} is defined twice")
    index = len(sk.names)
    sk.names.append(name)
    sk.parents.append(parent)
    tok.expect("{")
    tok.expect("OFFSET")
    offsets.append([tok.number("OFFSET value") for _ in range(3)])
    word, line = tok.next("CHANNELS")
    channels: list[str] = []
    if word == "CHANNELS":
        n = tok.number("channel count")
        if n != int(n) or not 0 <= n <= 6:
            raise InputError(path, f"line {line}: joint {name!r} has a bad channel count {n:g}")
        for _ in range(int(n)):
            ch, cline = tok.next("a channel name")
            if ch not in _POSITION + _ROTATION:
                raise InputError(path, f"line {cline}: joint {name!r}: unknown channel {ch!r}")
            if ch in channels:
                raise InputError(path, f"line {cline}: joint {name!r}: channel {ch} repeated")
            channels.append(ch)
        word, line = tok.next("JOINT, End Site or }")
    sk.channels.append(channels)
    sk.first_channel.append(sum(len(c) for c in sk.channels[:-1]))
    while word != "}":
        if word == "JOINT":
            child, _ = tok.next("a joint name")
            _parse_joint(tok, sk, child, index, offsets)
        elif word == "End":
            tok.expect("Site")
            tok.expect("{")
            tok.expect("OFFSET")
            end = np.array([tok.number("OFFSET value") for _ in range(3)])
            tok.expect("}")
            sk.end_sites.append((index, end))
        else:
            raise InputError(path, f"line {line}: expected JOINT, End Site or '}}', found {word!r}")
        word, line = tok.next("JOINT, End Site or }")


def parse_bvh(path: str | os.PathLike[str]) -> BvhSkeleton:
    """Parse a BVH file into a :class:`BvhSkeleton` (no kinematics, file units).

    Raises
    ------
    InputError
        On anything that is not a complete, consistent BVH file.
    """
    shown = os.fspath(path)
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as err:
        raise InputError(shown, f"cannot read: {err.strerror or err}") from None
    if not raw.strip():
        raise InputError(shown, "empty file")
    if b"\x00" in raw:
        raise InputError(shown, "not a BVH file (binary data)")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(shown, "not a BVH file (not text)") from None
    lines = text.splitlines()
    first = next((i for i, s in enumerate(lines) if s.strip()), 0)
    if lines[first].strip().upper() != "HIERARCHY":
        raise InputError(shown, f"line {first + 1}: not a BVH file (no HIERARCHY header)")
    motion_at = next((i for i, s in enumerate(lines) if s.strip() == "MOTION"), None)
    if motion_at is None:
        raise InputError(shown, "no MOTION section")

    sk = BvhSkeleton()
    tok = _Tokens(lines[first + 1 : motion_at], shown)
    tok.items = [(t, n + first + 1) for t, n in tok.items]
    offsets: list[list[float]] = []
    word, line = tok.next("ROOT")
    if word != "ROOT":
        raise InputError(shown, f"line {line}: expected ROOT, found {word!r}")
    root, _ = tok.next("the root's name")
    _parse_joint(tok, sk, root, -1, offsets)
    if tok.pos != len(tok.items):
        extra, line = tok.items[tok.pos]
        raise InputError(shown, f"line {line}: unexpected {extra!r} after the hierarchy")
    sk.offsets = np.asarray(offsets, dtype=float)
    _parse_motion(shown, lines, motion_at, sk)
    return sk


def _header_value(path: str, lines: list[str], i: int, key: str) -> str:
    if i >= len(lines) or not lines[i].strip().startswith(key):
        raise InputError(path, f"line {i + 1}: expected {key!r} after MOTION")
    return lines[i].strip()[len(key) :].strip()


def _parse_motion(path: str, lines: list[str], motion_at: int, sk: BvhSkeleton) -> None:
    frames_text = _header_value(path, lines, motion_at + 1, "Frames:")
    time_text = _header_value(path, lines, motion_at + 2, "Frame Time:")
    try:
        n_header = int(frames_text)
        frame_time = float(time_text)
    except ValueError:
        where = f"lines {motion_at + 2}-{motion_at + 3}"
        raise InputError(path, f"{where}: bad Frames / Frame Time values") from None
    if not (np.isfinite(frame_time) and frame_time > 0):
        raise InputError(path, f"line {motion_at + 3}: Frame Time must be positive: {time_text}")
    sk.frame_time = frame_time
    n_ch = sk.n_channels
    body = enumerate(lines[motion_at + 3 :], start=motion_at + 3)
    rows = [(i + 1, s) for i, s in body if s.strip()]
    if not rows:
        raise InputError(path, "MOTION section has no frames")
    values: list[str] = []
    for number, s in rows:
        cells = s.split()
        if len(cells) != n_ch:
            hint = " (file truncated?)" if number == rows[-1][0] and len(cells) < n_ch else ""
            raise InputError(path, f"line {number}: {len(cells)} values, expected {n_ch}{hint}")
        values.extend(cells)
    try:
        motion = np.array(values, dtype=float).reshape(len(rows), n_ch)
    except ValueError:
        bad = next(
            ((n, c) for n, s in rows for c in s.split() if not _is_float(c)), (rows[0][0], "?")
        )
        raise InputError(path, f"line {bad[0]}: {bad[1]!r} is not a number") from None
    if not np.all(np.isfinite(motion)):
        number = rows[int(np.nonzero(~np.isfinite(motion).all(axis=1))[0][0])][0]
        raise InputError(path, f"line {number}: non-finite value")
    if n_header != len(rows):
        sk.warnings.append(f"header says {n_header} frames, file has {len(rows)}: used the data")
    sk.motion = motion


def _is_float(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def forward_kinematics(sk: BvhSkeleton) -> tuple[np.ndarray, np.ndarray]:
    """World rotations and positions of every joint over all frames (file units).

    Returns
    -------
    R : ndarray, shape (T, J, 3, 3)
    x : ndarray, shape (T, J, 3)
    """
    n = sk.motion.shape[0]
    n_j = len(sk.names)
    R = np.empty((n, n_j, 3, 3))
    x = np.empty((n, n_j, 3))
    for j, (parent, chans) in enumerate(zip(sk.parents, sk.channels, strict=True)):
        cols = sk.motion[:, sk.first_channel[j] : sk.first_channel[j] + len(chans)]
        t_local = np.broadcast_to(sk.offsets[j], (n, 3)).copy()
        for k, axis in enumerate(_POSITION):
            if axis in chans:
                t_local[:, k] += cols[:, chans.index(axis)]
        rot = [c for c in chans if c in _ROTATION]
        if rot:
            seq = "".join(c[0] for c in rot)  # intrinsic, in the listed order
            angles = np.stack([cols[:, chans.index(c)] for c in rot], axis=1)
            R_local = Rotation.from_euler(seq, angles, degrees=True).as_matrix()
        else:
            R_local = np.broadcast_to(np.eye(3), (n, 3, 3))
        if parent < 0:
            R[:, j] = R_local
            x[:, j] = t_local
        else:
            R[:, j] = R[:, parent] @ R_local
            x[:, j] = x[:, parent] + np.einsum("tab,tb->ta", R[:, parent], t_local)
    return R, x


def rest_height(sk: BvhSkeleton) -> float:
    """Largest extent of the rest pose (all channels zero, root at its OFFSET), file units."""
    pts = np.zeros((len(sk.names), 3))
    for j, parent in enumerate(sk.parents):
        pts[j] = sk.offsets[j] + (pts[parent] if parent >= 0 else 0.0)
    ends = [pts[p] + off for p, off in sk.end_sites]
    allp = np.vstack([pts, *ends]) if ends else pts
    return float(np.max(allp.max(axis=0) - allp.min(axis=0)))


def infer_unit(height: float) -> str:
    """The unit of :data:`UNIT_SCALES` that makes ``height`` closest to 1.7 m (log scale)."""
    if not height > 0:
        return "m"
    return min(UNIT_SCALES, key=lambda u: abs(np.log(height * UNIT_SCALES[u] / _PERSON_HEIGHT_M)))


def read_bvh(
    path: str | os.PathLike[str],
    body: str | None = "RightHand",
    scale: float | str | None = None,
    end_sites: bool = True,
) -> PoseRecording:
    """Read a BVH file: the world pose of joint ``body`` and the world positions of all joints.

    Parameters
    ----------
    path : str or PathLike
    body : str or None
        Joint whose pose becomes ``position`` / ``orientation`` (default ``"RightHand"``, the
        CMU skeleton's wrist); None means the default.
    scale : float, str or None
        Metres per file unit (a number), a unit name of :data:`UNIT_SCALES` (``"cmu"``, ``"cm"``,
        ...), or None to infer it from the rest-pose height (see the module docstring).
    end_sites : bool
        Also return the ``End Site`` points as markers named ``<parent>_end``.

    Returns
    -------
    PoseRecording
        In metres (``units="m"``; ``units_source`` ``"option"`` or ``"inferred"``); ``markers``
        holds every joint's world position; ``info`` the unit, the scale and the joint list.

    Raises
    ------
    InputError
        Malformed file, or no joint called ``body`` (the message lists the joints).
    """
    shown = os.fspath(path)
    body = "RightHand" if body is None else body
    sk = parse_bvh(path)
    if body not in sk.names:
        raise InputError(shown, f"no joint {body!r}; joints: {', '.join(sk.names)}")
    height = rest_height(sk)
    if scale is None:
        unit = infer_unit(height)
        metres = UNIT_SCALES[unit]
        source = "inferred"
    elif isinstance(scale, str):
        if scale not in UNIT_SCALES:
            raise InputError(shown, f"unknown BVH unit {scale!r}; known: {', '.join(UNIT_SCALES)}")
        unit, metres, source = scale, UNIT_SCALES[scale], "option"
    else:
        if not (np.isfinite(scale) and scale > 0):
            raise InputError(shown, f"BVH scale must be a positive number, not {scale!r}")
        unit, metres, source = f"{scale:g} m", float(scale), "option"
    R, x = forward_kinematics(sk)
    j = sk.names.index(body)
    n = sk.motion.shape[0]
    markers = {name: x[:, k] * metres for k, name in enumerate(sk.names)}
    if end_sites:
        for parent, off in sk.end_sites:
            name = f"{sk.names[parent]}_end"
            if name not in markers:
                markers[name] = (x[:, parent] + R[:, parent] @ off) * metres
    warnings = list(sk.warnings)
    if source == "inferred":
        warnings.append(
            f"BVH units inferred as {unit!r} ({metres:g} m per unit) from a rest-pose "
            f"height of {height:g} units"
        )
    return PoseRecording(
        path=shown,
        t=np.arange(n) * sk.frame_time,
        position=x[:, j] * metres,
        orientation=Rotation.from_matrix(R[:, j]).as_quat(),
        markers=markers,
        units="m",
        units_source=source,
        frames=np.arange(n),
        rate=1.0 / sk.frame_time,
        warnings=warnings,
        info={
            "format": "bvh",
            "body": body,
            "unit": unit,
            "metres_per_unit": metres,
            "rest_height_units": height,
            "joints": list(sk.names),
            "frame_time": sk.frame_time,
        },
    )
