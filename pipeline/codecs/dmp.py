"""DMP models as ``/dmp/model`` messages (``imitate_msgs/msg/DMP``) and back, losslessly.

One message per primitive (segment x DOF group). Every entry of the model's ``get_params()``
has a field, float64 arrays stay float64, so ``decode(encode(m))`` rebuilds a model whose
parameters -- and therefore rollouts -- are bit-identical. The fit stage's
:class:`stages.fit.Primitive` carries the message's bookkeeping (label, index, group, DOF names,
segment start, frame).

Rhythmic models (``imitate fit --model rhythmic``, kind ``"rhythmic"``) use the same message
without new fields (a discrete fit's messages are byte for byte what they were): ``duration``
is the period, ``goal`` the anchor, ``weights``/``centers``/``widths`` the von Mises basis's,
``width_rule`` ``"vonmises"``, ``formulation`` ``"ijspeert2013"`` (the paper's rhythmic system),
``alpha_x`` 0, ``y0``/``yd0`` the limit cycle's state at phase 0 (for readers; the model
recomputes it) and ``q0`` the reference orientation of a pose primitive's rotation vector
(:attr:`stages.fit.Primitive.reference`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from imitate.dmp import CartesianDMP, model_from_params
from imitate.pipeline.log import LogReader, LogWriter, seconds_to_ns
from imitate.pipeline.messages import header, msgclass, time_ns
from imitate.stages.errors import InputError
from imitate.stages.fit import GROUP_ORDER, PROMP_REFUSED, Primitive, Primitives

TOPIC = "/dmp/model"
MSGTYPE = "imitate_msgs/msg/DMP"
_EMPTY = np.zeros(0)


def _f(a: Any) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1))


def _encode_rhythmic(p: Primitive, q: dict[str, Any], stamp: int) -> Any:
    """A rhythmic model in the same message, no new fields (a discrete fit's log is unchanged):
    ``formulation`` "ijspeert2013" (the paper's rhythmic system), ``width_rule`` "vonmises",
    ``duration`` the period, ``goal`` the anchor, ``y0``/``yd0`` the limit cycle's state at phase
    0 (for readers; the model recomputes it), ``q0`` the orientation reference of ``rx, ry, rz``
    (empty without), ``alpha_x`` 0 (no decaying phase)."""
    y0, yd0 = p.model.limit_cycle()
    return msgclass(MSGTYPE)(
        header=header(stamp, p.frame_id), name=p.label, index=int(p.index), group=p.group,
        kind="rhythmic", formulation="ijspeert2013", dof_names=list(p.dof_names),
        n_dims=int(q["n_dims"]), n_basis=int(q["n_basis"]), alpha_y=float(q["alpha_y"]),
        beta_y=float(q["beta_y"]), alpha_z=0.0, beta_z=0.0, alpha_x=0.0,
        width_rule="vonmises", overlap=float(q["overlap"]), method="trajectory",
        orientation_method="", regularization=float(q["regularization"]), refine=0,
        duration=float(q["period"]), segment_start=float(p.segment_start),
        centers=_f(q["centers"]), widths=_f(q["widths"]), weights=_f(q["weights"]),
        y0=_f(y0), goal=_f(q["anchor"]), yd0=_f(yd0), orientation_weights=_EMPTY,
        q0=_EMPTY if p.reference is None else _f(p.reference), q_goal=_EMPTY, omega0=_EMPTY,
        alpha_g=0.0,
    )


def _decode_rhythmic(msg: Any) -> tuple[Any, np.ndarray | None]:
    """The RhythmicDMP of a message written by :func:`_encode_rhythmic`, and its reference."""
    n, d = int(msg.n_basis), int(msg.n_dims)
    a = np.asarray
    model = model_from_params({
        "kind": "rhythmic", "n_dims": d, "n_basis": n, "alpha_y": float(msg.alpha_y),
        "beta_y": float(msg.beta_y), "overlap": float(msg.overlap),
        "regularization": float(msg.regularization),
        "centers": a(msg.centers, dtype=float).copy(), "widths": a(msg.widths, dtype=float).copy(),
        "weights": a(msg.weights, dtype=float).reshape(d, n),
        "anchor": a(msg.goal, dtype=float).copy(), "period": float(msg.duration),
    })
    q0 = a(msg.q0, dtype=float)
    return model, (q0.copy() if q0.size == 4 else None)


def encode(p: Primitive, start_time_ns: int = 0) -> Any:
    """The ``imitate_msgs/msg/DMP`` message of one primitive."""
    q = p.model.get_params()
    kind = q["kind"]
    stamp = int(start_time_ns) + round(p.segment_start * 1e9)
    if kind == "rhythmic":
        return _encode_rhythmic(p, q, stamp)
    ori = kind in ("orientation", "cartesian")
    return msgclass(MSGTYPE)(
        header=header(stamp, p.frame_id),
        name=p.label,
        index=int(p.index),
        group=p.group,
        kind=kind,
        formulation=q["formulation"],
        dof_names=list(p.dof_names),
        n_dims=int(q.get("n_dims", 0)),
        n_basis=int(q["n_basis"]),
        alpha_y=float(q.get("alpha_y", 0.0)),
        beta_y=float(q.get("beta_y", 0.0)),
        alpha_z=float(q.get("alpha_z", 0.0)),
        beta_z=float(q.get("beta_z", 0.0)),
        alpha_x=float(q["alpha_x"]),
        width_rule=q["width_rule"],
        overlap=float(q["overlap"]),
        method=q["method"],
        orientation_method=q.get("orientation_method", q["method"] if kind == "orientation"
                                 else ""),
        regularization=float(q["regularization"]),
        refine=int(q.get("refine", 0)),
        duration=float(q["duration"]),
        segment_start=float(p.segment_start),
        centers=_f(q["centers"]),
        widths=_f(q["widths"]),
        weights=_f(q["weights"]) if kind != "orientation" else _EMPTY,
        y0=_f(q["y0"]) if kind != "orientation" else _EMPTY,
        goal=_f(q["goal"]) if kind != "orientation" else _EMPTY,
        yd0=_f(q["yd0"]) if kind != "orientation" else _EMPTY,
        orientation_weights=_f(q["orientation_weights"] if kind == "cartesian" else
                               q["weights"]) if ori else _EMPTY,
        q0=_f(q["q0"]) if ori else _EMPTY,
        q_goal=_f(q["q_goal"] if kind == "cartesian" else q["goal"]) if ori else _EMPTY,
        omega0=_f(q["omega0"]) if ori else _EMPTY,
        alpha_g=float(q.get("alpha_g", 0.0)),
    )


def decode(msg: Any, start_time_ns: int = 0, where: str | None = None) -> Primitive:
    """A :class:`stages.fit.Primitive` (with its model) from one message."""
    try:
        model, ref = _decode_rhythmic(msg) if str(msg.kind) == "rhythmic" else \
            (_decode_discrete(msg), None)
    except (ValueError, KeyError) as exc:
        raise InputError(where, f"{TOPIC}: primitive {msg.name!r}: {exc}") from None
    return Primitive(
        label=str(msg.name), index=int(msg.index), group=str(msg.group),
        dof_names=[str(x) for x in msg.dof_names], model=model,
        segment_start=float(msg.segment_start), frame_id=str(msg.header.frame_id),
        reference=ref,
    )


def _decode_discrete(msg: Any) -> Any:
    """The DMP, OrientationDMP or CartesianDMP of one message (ValueError/KeyError if bad)."""
    kind = str(msg.kind)
    n, d = int(msg.n_basis), int(msg.n_dims)
    a = np.asarray
    p: dict[str, Any] = {
        "kind": kind,
        "formulation": str(msg.formulation),
        "n_basis": n,
        "alpha_x": float(msg.alpha_x),
        "width_rule": str(msg.width_rule),
        "overlap": float(msg.overlap),
        "method": str(msg.method),
        "regularization": float(msg.regularization),
        "centers": a(msg.centers, dtype=float).copy(),
        "widths": a(msg.widths, dtype=float).copy(),
        "duration": float(msg.duration),
        # logs written before the goal filter have no alpha_g: the model's default
        "alpha_g": float(getattr(msg, "alpha_g", 0.0)) or None,
    }
    if kind in ("position", "cartesian"):
        p.update(
            n_dims=d, alpha_y=float(msg.alpha_y), beta_y=float(msg.beta_y),
            weights=a(msg.weights, dtype=float).reshape(d, n),
            y0=a(msg.y0, dtype=float).copy(), goal=a(msg.goal, dtype=float).copy(),
            yd0=a(msg.yd0, dtype=float).copy(),
        )
    if kind == "orientation":
        p.update(
            alpha_z=float(msg.alpha_z), beta_z=float(msg.beta_z), refine=int(msg.refine),
            weights=a(msg.orientation_weights, dtype=float).reshape(3, n),
            q0=a(msg.q0, dtype=float).copy(), goal=a(msg.q_goal, dtype=float).copy(),
            omega0=a(msg.omega0, dtype=float).copy(),
        )
    if kind == "cartesian":
        p.update(
            alpha_z=float(msg.alpha_z), beta_z=float(msg.beta_z),
            orientation_method=str(msg.orientation_method),
            refine=int(msg.refine),
            orientation_weights=a(msg.orientation_weights, dtype=float).reshape(3, n),
            q0=a(msg.q0, dtype=float).copy(), q_goal=a(msg.q_goal, dtype=float).copy(),
            omega0=a(msg.omega0, dtype=float).copy(),
        )
    return model_from_params(p)


def write_models(log: LogWriter, primitives: list[Primitive], start_time_ns: int = 0,
                 ns: str = "") -> None:
    """Write every primitive to ``<ns>/dmp/model`` (log time = recording start + segment
    start)."""
    for p in primitives:
        msg = encode(p, start_time_ns)
        log.write(f"{ns}{TOPIC}", MSGTYPE, msg, time_ns(msg.header.stamp))


def read_models(reader: LogReader, ns: str = "") -> list[Primitive]:
    """All primitives of ``<ns>/dmp/model``, in execution order (index, then group, in the
    order a fit lists them)."""
    topic = f"{ns}{TOPIC}"
    if topic not in reader.topics:
        if "/promp/model" in reader.topics:
            raise InputError(reader.name, PROMP_REFUSED)
        raise InputError(reader.name, f"no {topic} topic (is this a fit or generalize log?)")
    out = [decode(m.msg, where=reader.name) for m in reader.messages(topics=[topic])]
    rank = {g: i for i, g in enumerate(GROUP_ORDER)}
    return sorted(out, key=lambda p: (p.index, rank.get(p.group, len(rank)), p.group))


def write_primitives(log: LogWriter, prims: Primitives, ns: str = "") -> None:
    """The models (``<ns>/dmp/model``) and their reproduction (``<ns>/dmp/rollout/pose``,
    ``.../joints``, ``.../aperture``) of a :class:`~imitate.stages.fit.Primitives`."""
    write_models(log, prims.items, int(prims.start_time_ns), ns)
    write_reproduction(log, prims, f"{ns}/dmp/rollout")


def write_reproduction(log: LogWriter, prims: Primitives, prefix: str) -> None:
    """``<prefix>/pose`` (PoseStamped), ``<prefix>/joints`` (JointState) and
    ``<prefix>/aperture`` (ScalarStamped) of ``prims.reproduction``, for the groups it has, and
    ``<prefix>/path`` (MarkerArray, once at the start: the whole path as a line strip in the
    DMP's colour, for Foxglove's 3D panel)."""
    from imitate.pipeline.codecs.markers import PALETTE, marker_array, path_marker

    start = int(prims.start_time_ns)
    ro = prims.reproduction
    for group in ("pose", "position"):
        if group in ro:
            r = ro[group]
            Q = r.get("orientation")
            if Q is None:
                Q = np.tile([0.0, 0.0, 0.0, 1.0], (len(r["t"]), 1))
            t_ns = seconds_to_ns(r["t"], start)
            log.write_poses(f"{prefix}/pose", t_ns, r["position"][:, :3], Q, prims.frame_id)
            if len(t_ns):
                line = path_marker("dmp", 0, prims.frame_id, r["position"][:, :3],
                                   PALETTE["dmp"], int(t_ns[0]))
                log.write(f"{prefix}/path", "visualization_msgs/msg/MarkerArray",
                          marker_array([line]), int(t_ns[0]))
    if "joints" in ro:
        r = ro["joints"]
        log.write_joint_states(f"{prefix}/joints", seconds_to_ns(r["t"], start),
                               list(prims.joint_names), r["position"])
    if "aperture" in ro:
        r = ro["aperture"]
        log.write_scalars(f"{prefix}/aperture", seconds_to_ns(r["t"], start),
                          r["position"][:, 0], prims.frame_id)


def read_reproduction(reader: LogReader, prefix: str, items: list[Primitive], start: int
                      ) -> tuple[dict[str, dict[str, np.ndarray]], list[str]]:
    """What :func:`write_reproduction` wrote under ``prefix`` (t in s from ``start``), and the
    joint names."""
    repro: dict[str, dict[str, np.ndarray]] = {}
    if f"{prefix}/pose" in reader.topics:
        ps = reader.poses(f"{prefix}/pose")
        group = "pose" if any(p.group == "pose" for p in items) else "position"
        repro[group] = {"t": (ps.t_ns - start) / 1e9, "position": ps.position}
        if group == "pose":
            repro[group]["orientation"] = ps.orientation
    joint_names: list[str] = []
    if f"{prefix}/joints" in reader.topics:
        js = reader.joint_states(f"{prefix}/joints")
        repro["joints"] = {"t": (js.t_ns - start) / 1e9, "position": js.position}
        joint_names = list(js.names)
    if f"{prefix}/aperture" in reader.topics:
        t, a = reader.scalars(f"{prefix}/aperture")
        repro["aperture"] = {"t": (t - start) / 1e9, "position": a[:, None]}
    return repro, joint_names


def read_primitives_log(reader: LogReader, ns: str = "") -> Primitives:
    """The primitives of ``<ns>/dmp/model`` and their reproduction, as written by
    :func:`write_primitives` (``info`` and ``params`` are the caller's)."""
    reader.prefetch([t for t in (f"{ns}{TOPIC}", f"{ns}/dmp/rollout/pose",
                                 f"{ns}/dmp/rollout/joints", f"{ns}/dmp/rollout/aperture")
                     if t in reader.topics])  # one pass over the log
    items = read_models(reader, ns)
    first = next(reader.messages(topics=[f"{ns}{TOPIC}"])).msg
    start = time_ns(first.header.stamp) - round(float(first.segment_start) * 1e9)
    repro, joint_names = read_reproduction(reader, f"{ns}/dmp/rollout", items, start)
    return Primitives(items, repro, {}, items[0].frame_id if items else "capture", start,
                      joint_names)


def read_primitives(reader: LogReader) -> dict[str, CartesianDMP]:
    """The Cartesian (pose) primitives by segment label, for the simulate stage.

    :meth:`Primitives.pose` of the log's models; an error naming the log when there is none
    (or when they are rhythmic).
    """
    try:
        out = Primitives(read_models(reader)).pose()
    except InputError as exc:
        raise InputError(reader.name, exc.message) from None
    if not out:
        raise InputError(reader.name, f"{TOPIC} holds no pose (position + orientation) primitive")
    return out
