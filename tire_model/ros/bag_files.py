"""rosbag2 bags without ROS: offline replay through the core, comparison, format check.

Built on the ``rosbags`` library, which writes version-9 rosbag2 bags (mcap or sqlite3) with
the Jazzy type hashes. ``replay`` runs :class:`~tire_model.tire_grid.TireGrid` over the
wheel states of a bag exactly as ``tire_node`` does (message stamps, the node's rate and
substeps) and writes the topics the node would publish, with the same values.
"""
from __future__ import annotations

import math
import os
import re
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from .. import node_config
from . import bag_storage, cdr, replay_batch
from ..node_config import NodeConfig
from .messages import MessagePath
from ..tire_grid import N_SAMPLE

STATE, LOAD = "wheels/{}/state", "wheels/{}/load"
OUTPUTS = {"wrench": "geometry_msgs/msg/WrenchStamped",
           "contact_wrench": "geometry_msgs/msg/WrenchStamped",
           "slip": "std_msgs/msg/Float64MultiArray"}


from .bag_storage import BagError, typestore  # noqa: F401  (part of this module's API)


def _stamp_ns(header) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def _reader(path):
    """An open reader (bag_storage.Reader: checked metadata, errors that name the bag)."""
    return bag_storage.Reader(path)


def _progress(label: str, done: int, total: int, shown: list) -> None:
    pct = int(100 * done / max(total, 1))
    if pct >= shown[0] + 5 or done == total:
        shown[0] = pct
        bar = "#" * (pct // 5)
        print(f"\r{label} [{bar:<20}] {pct:3d} %", end="" if done < total else "\n",
              file=sys.stderr, flush=True)


# --- replay ----------------------------------------------------------------------------------
BATCH = 20000        # output messages handed to the writer at once


@dataclass(frozen=True)
class Topic:
    """A topic of a bag as its metadata.yaml lists it."""
    topic: str
    msgtype: str
    msgcount: int


def _topics(info: dict) -> list[Topic]:
    return [Topic(e["topic_metadata"]["name"], e["topic_metadata"]["type"], e["message_count"])
            for e in info["topics_with_message_count"]]


def _read_inputs(bag: str, info: dict, topics: list[Topic], batch: bool, decode,
                 keep_all: bool):
    """The messages of ``topics`` in the rosbags reader's order, decoded as they are read:
    (topic index, log times, buf, starts, lengths, plain, fixed, stamps, rows), where
    ``decode(which, buf, starts, lengths, (stamps, rows))`` gives plain and fixed and fills
    stamps and rows (replay_batch.decode_states). Message i is ``buf[starts[i]:starts[i] +
    lengths[i]]`` for every message if ``keep_all``, else at least for those not ``plain``
    (the others: ``starts[i]`` -1, their rows say it all; so a long bag is not held in
    memory).

    ``batch``: the mcap chunks are read and decoded one by one
    (tire_model.ros.bag_fast.read_topics) when the bag is one mcap file whose message
    counts match its metadata; else, and for sqlite3, read message by message through
    rosbags (which also reports damage) and decoded at once."""
    parts, out = [], {}

    def visit(buf, which, times, starts, lengths):
        a, k = out["at"], len(which)
        if a + k > len(out["stamps"]):
            return False                  # more messages than the metadata says
        plain, fixed = decode(which, buf, starts, lengths,
                              (out["stamps"][a:a + k], out["rows"][a:a + k]))
        out["at"] = a + k
        keep = keep_all or not plain.all()
        parts.append((buf if keep else None, which, times, starts, lengths, plain, fixed))
        return True

    def allocate(n):
        out.update(at=0, stamps=np.zeros(n, dtype=np.int64), rows=np.zeros((n, N_SAMPLE)))
    files = info["relative_file_paths"]
    if batch and topics and info.get("storage_identifier") == "mcap" and len(files) == 1:
        from . import bag_fast
        allocate(sum(t.msgcount for t in topics))
        if bag_fast.read_topics(os.path.join(bag, files[0]),
                                [(t.topic, t.msgtype) for t in topics], visit):
            counts = np.zeros(len(topics), dtype=np.int64)
            for p in parts:
                counts += np.bincount(p[1], minlength=len(topics))
            if parts and all(int(counts[k]) == t.msgcount for k, t in enumerate(topics)):
                return _joined(parts, out["stamps"], out["rows"])
        parts.clear()
    which, times, raws = [], [], []
    with _reader(bag) as reader:
        index = {(t.topic, t.msgtype): k for k, t in enumerate(topics)}
        conns = [c for c in reader.connections if (c.topic, c.msgtype) in index]
        for c, t, raw in reader.messages(connections=conns):
            which.append(index[(c.topic, c.msgtype)])
            times.append(t)
            raws.append(bytes(raw))
    lengths = np.fromiter(map(len, raws), dtype=np.int64, count=len(raws))
    starts = np.zeros(len(raws), dtype=np.int64)
    if len(raws):
        np.cumsum(lengths[:-1], out=starts[1:])
    allocate(len(raws))
    visit(np.frombuffer(b"".join(raws), dtype=np.uint8), np.array(which, dtype=np.int64),
          np.array(times, dtype=np.uint64), starts, lengths)
    return _joined(parts, out["stamps"], out["rows"])


def _joined(parts, stamps, rows):
    """_read_inputs' arrays of the parts (chunks) in file order, sorted by log time (ties in
    file order: the rosbags reader's order); the bytes of the kept parts in one buffer."""
    kept = [p[0] for p in parts if p[0] is not None]
    buf = (np.concatenate(kept) if len(kept) > 1 else kept[0]) if kept else \
        np.empty(0, np.uint8)
    starts, at = [], 0
    for p in parts:
        if p[0] is None:
            starts.append(np.full(len(p[1]), -1, dtype=np.int64))
        else:
            starts.append(p[3] + at)
            at += len(p[0])
    cols = [np.concatenate([p[j] for p in parts]) if len(parts) > 1 else parts[0][j]
            for j in range(1, 7)]
    cols[2] = np.concatenate(starts)
    cols += [stamps, rows]
    order = np.argsort(cols[1], kind="stable")
    if len(order) and not (order[1:] > order[:-1]).all():
        cols = [c[order] for c in cols]
    which, times, starts, lengths, plain, fixed, stamps, rows = cols
    return which, times, buf, starts, lengths, plain, fixed, stamps, rows


class _Outputs:
    """Output messages of the tick-by-tick replay, handed to the writer in batches
    (``batch``) or written one by one (the per-message path, kept for comparison)."""

    def __init__(self, out, batch: bool, conn_of: dict):
        self.out, self.batch = out, batch
        self.conns = list(conn_of.values())
        self.index = {key: k for k, key in enumerate(conn_of)}
        self.which, self.times, self.raw = [], [], []
        self.written = 0

    def add(self, key, stamp: int, raw: bytes) -> None:
        if key not in self.index:
            return
        self.written += 1
        if not self.batch:
            self.out.write(self.conns[self.index[key]], stamp, raw)
            return
        self.which.append(self.index[key])
        self.times.append(stamp)
        self.raw.append(raw)
        if len(self.raw) >= BATCH:
            self.flush()

    def flush(self) -> None:
        if not self.raw:
            return
        lengths = np.fromiter(map(len, self.raw), dtype=np.int64, count=len(self.raw))
        starts = np.zeros(len(lengths), dtype=np.int64)
        np.cumsum(lengths[:-1], out=starts[1:])
        data = np.frombuffer(b"".join(self.raw), dtype=np.uint8)
        self.out.write_batch(self.conns, np.array(self.which, dtype=np.int64),
                             np.array(self.times, dtype=np.int64), data, starts, lengths)
        self.which, self.times, self.raw = [], [], []


def _replay_ticks(path, ticks, order, is_state, wheel_of, stamps, raw_of, wheels, sink,
                  progress) -> int:
    """The replay tick by tick: each input fed to ``path`` when its tick comes, the grid
    advanced, the outputs written (as the node does on /clock)."""
    shown = [-5]
    feed, stamps = order.tolist(), stamps.tolist()
    nxt = 0

    def write_outputs():
        stamp = path.grid.model_ns
        for w, kind, raw in path.outputs():
            sink.add((w, kind), stamp, raw)
    for k, now in enumerate(ticks):
        while nxt < len(feed) and stamps[feed[nxt]] <= now:
            i = feed[nxt]
            w = wheels[wheel_of[i]]
            if is_state[i]:
                path.on_state(w, raw_of(i), now)
                # lock-step (README "Co-simulation"): as the node, after every input
                if path.lockstep and path.advance_lockstep() > 0:
                    write_outputs()
            else:
                path.on_load(w, raw_of(i))
            nxt += 1
        if path.lockstep:
            continue
        n = path.advance_to(now)
        if progress and len(ticks) > 2000:
            _progress("tire-bag replay: model", k + 1, len(ticks), shown)
        if n <= 0:
            continue
        write_outputs()
    sink.flush()
    return sink.written


def replay(in_bag: str, cfg: NodeConfig, out_bag: str, storage: str = "mcap",
           with_inputs: bool = False, progress: bool = True, batch: bool = True) -> dict:
    """Run the node's model over the wheel states of ``in_bag``; write its outputs.

    The inputs go through :class:`~tire_model.ros.messages.MessagePath`, the node's own
    message path, fed in stamp order as the clock reaches them; ticks fall on multiples of
    1 / rate_hz from the first input stamp on, as a node on ``/clock`` sees them when the
    bag is played with ``tire-bag play --clock``. Returns counts and timings.

    ``batch`` (default): the bag is read and written in bulk (tire_model.ros.bag_fast) and,
    where :func:`replay_batch.applicable`, modelled over all ticks at once
    (tire_model.ros.replay_batch); ``batch=False``: message by message through rosbags and
    MessagePath tick by tick, as the node runs. Both write the same messages.
    """
    tir = node_config.load_tires(cfg)
    path = MessagePath(cfg, tir)
    info = bag_storage.checked_metadata(in_bag)
    wheels = cfg.wheel_names
    topic_of = {}     # topic -> (wheel, 'state' or 'load', namespace prefix ending in '/')
    for c in _topics(info):
        for w in wheels:
            for kind, pattern in (("state", STATE), ("load", LOAD)):
                suffix = pattern.format(w)
                if c.topic.endswith("/" + suffix):
                    topic_of[c.topic] = (w, kind, c.topic[: -len(suffix)])
    want = {"state": "nav_msgs/msg/Odometry", "load": "geometry_msgs/msg/WrenchStamped"}
    for c in _topics(info):
        if c.topic in topic_of and c.msgtype != want[topic_of[c.topic][1]]:
            raise BagError(f"{in_bag}: {c.topic} has type {c.msgtype}, tire_node reads "
                           f"{want[topic_of[c.topic][1]]} there")
    if not any(kind == "state" for _, kind, _ in topic_of.values()):
        raise BagError(f"{in_bag}: no wheel-state topic wheels/<w>/state for the wheels "
                       f"{', '.join(wheels)}")
    started = time.perf_counter()
    conns = [c for c in _topics(info) if c.topic in topic_of]
    c_wheel = np.array([wheels.index(topic_of[c.topic][0]) for c in conns], dtype=np.int64)
    c_state = np.array([topic_of[c.topic][1] == "state" for c in conns], dtype=np.bool_)
    period = int(round(1e9 / cfg.rate_hz))
    bulk = batch and replay_batch.applicable(cfg, period) is None

    def decode(which, buf, starts, lengths, out):
        """Wheel states in the fixed layout: checked and made samples by one compiled call."""
        plain, fixed, _, _ = replay_batch.decode_states(
            cfg, tir, np.where(c_state[which], c_wheel[which], -1), buf, starts, lengths, out)
        return plain, fixed
    which, logtimes, buf, starts, lengths, plain, fixed, stamps, rows = _read_inputs(
        in_bag, info, conns, batch, decode, keep_all=with_inputs or not bulk)
    n = len(which)

    def raw_of(i: int) -> bytes:
        return buf[starts[i]:starts[i] + lengths[i]].tobytes()
    wheel_of, is_state = c_wheel[which], c_state[which]
    decodable = fixed.copy()
    for i in np.flatnonzero(~fixed).tolist():    # other layouts and loads: one by one
        if is_state[i]:
            decoded = path.decode_state(raw_of(i))
            decodable[i] = decoded is not None
            stamps[i] = decoded[0] if decoded is not None else int(logtimes[i])
        else:
            try:
                stamps[i] = cdr.decode_wrench_stamped(raw_of(i))[0]
            except cdr.CdrError:
                stamps[i] = int(logtimes[i])
    # inputs as they reach a node: in timer mode in stamp order, each fed when its tick
    # comes; in lock-step in the bag's order, every one (the node steps on each input, not
    # on the clock, and a stamp going back is a client restart: README "Co-simulation")
    lockstep = cfg.mode == "lockstep"
    order = np.arange(n) if lockstep else np.lexsort((np.arange(n), stamps))
    # each wheel's outputs in the namespace of its last state input
    states = order[is_state[order]]
    _, first_at = np.unique(wheel_of[states], return_index=True)
    prefix_of = {}
    for k in wheel_of[states[np.sort(first_at)]].tolist():
        mine = states[wheel_of[states] == k]
        prefix_of[wheels[k]] = topic_of[conns[which[mine[-1]]].topic][2]
    good = is_state & decodable
    if not good.any():
        raise BagError(f"{in_bag}: no wheel state for the wheels {', '.join(wheels)}")
    first, last = int(stamps[good].min()), int(stamps[good].max())
    t = -(-first // period) * period
    ticks = range(t, last + (period if lockstep else 1), period)   # lock-step: to the last
    feed_tick = np.maximum(0, -(-(stamps - t) // period))
    order = order[feed_tick[order] < len(ticks)]      # never fed: after the last tick
    kinds = [k for k in OUTPUTS if k in getattr(cfg, "output_rates", OUTPUTS)]
    out = _writer(out_bag, storage)
    ts = typestore()
    with out:
        conn_of = {}
        for w, prefix in prefix_of.items():
            for kind in kinds:
                conn_of[(w, kind)] = out.add_connection(f"{prefix}wheels/{w}/{kind}",
                                                        OUTPUTS[kind], typestore=ts)
        if with_inputs:
            present = np.unique(which).tolist()          # in the order of first appearance
            present.sort(key=lambda k: int(np.argmax(which == k)))
            in_conns = [out.add_connection(conns[k].topic, conns[k].msgtype, typestore=ts)
                        for k in present]
            lut = np.zeros(len(conns), dtype=np.int64)
            lut[present] = np.arange(len(present))
            for a in range(0, n, BATCH):
                sl = slice(a, a + BATCH)
                out.write_batch(in_conns, lut[which[sl]], logtimes[sl].astype(np.int64), buf,
                                starts[sl], lengths[sl])
        if bulk:          # the whole bag at once (replay_batch: the same rules and bytes)
            feed = order[~plain[order]].tolist()
            accepted = {}
            for i in feed:                # loads, other layouts, rejections: the node's path
                w = wheels[wheel_of[i]]
                if not is_state[i]:
                    path.on_load(w, raw_of(i))
                    continue
                sample = path.on_state(w, raw_of(i), ticks[feed_tick[i]])
                if sample is not None:
                    accepted[i] = sample
            # each wheel's samples: (stamps, row indices) in feed order; the rows of the
            # states the node's path accepted are appended to the decoded ones
            samples = {}
            pos = np.empty(n, dtype=np.int64)
            pos[order] = np.arange(len(order))
            row_of = dict(zip(accepted, range(n, n + len(accepted))))
            if accepted:
                rows = np.concatenate([rows, np.array([a.row for a in accepted.values()])])
            for k, w in enumerate(wheels):
                mine = order[(wheel_of[order] == k) & is_state[order]]
                ok = mine[plain[mine]]
                path.stats[w].received += len(ok)
                extra = [i for i in accepted if wheel_of[i] == k]
                idx = np.concatenate([ok, np.array(extra, dtype=np.int64)])
                idx = idx[np.argsort(pos[idx], kind="stable")]
                st, at = stamps[idx], idx.copy()
                if extra:
                    for q in np.flatnonzero(np.isin(idx, extra)).tolist():
                        st[q], at[q] = accepted[int(idx[q])].stamp_ns, row_of[int(idx[q])]
                samples[w] = (st, at)
            written = replay_batch.run(cfg, tir, samples, rows, ticks, out, conn_of)
        else:             # tick by tick through the node's message path
            written = _replay_ticks(path, ticks, order, is_state, wheel_of, stamps, raw_of,
                                    wheels, _Outputs(out, batch, conn_of), progress)
    elapsed = time.perf_counter() - started
    rejected = sum(st.rejected_total for st in path.stats.values())
    return {"inputs": n, "rejected": rejected, "ticks": len(ticks),
            "outputs": written, "seconds": elapsed,
            "bag_seconds": (last - first) * 1e-9,
            "wheels": sorted(prefix_of),
            "rejected_by_kind": {w: dict(st.rejected) for w, st in path.stats.items()
                                 if st.rejected}}


def _writer(path, storage, live: bool = False):
    """A new bag (see bag_storage.writer: chunk CRCs, bounded flushes, ros_distro)."""
    return bag_storage.writer(path, storage, live)


# --- compare ---------------------------------------------------------------------------------
def _leaves(obj, prefix=""):
    """Numeric leaves of a decoded message: {field path: float} (strings compared apart)."""
    out, text = {}, {}
    for name in getattr(obj, "__dataclass_fields__", {}):
        if name == "__msgtype__":
            continue
        value = getattr(obj, name)
        path = f"{prefix}{name}"
        if hasattr(value, "__dataclass_fields__"):
            sub, subtext = _leaves(value, path + ".")
            out.update(sub)
            text.update(subtext)
        elif isinstance(value, str):
            text[path] = value
        elif isinstance(value, (list, tuple)):
            for i, item in enumerate(value):
                if hasattr(item, "__dataclass_fields__"):
                    sub, subtext = _leaves(item, f"{path}[{i}].")
                    out.update(sub)
                    text.update(subtext)
        elif isinstance(value, np.ndarray):
            for i, item in enumerate(value.ravel()):
                out[f"{path}[{i}]"] = float(item)
        elif isinstance(value, (int, float, np.number)) and not isinstance(value, bool):
            out[path] = float(value)
    return out, text


def _key(msg, logtime: int) -> int:
    """The stamp a message is matched by: header.stamp; for tire_model slip arrays the model
    time in data[0] (their documented layout); else the log time."""
    header = getattr(msg, "header", None)
    if header is not None:
        return _stamp_ns(header)
    layout = getattr(msg, "layout", None)
    if layout is not None and layout.dim and layout.dim[0].label.startswith("t,"):
        return int(round(float(msg.data[0]) * 1e9))
    return logtime


def read_topics(path: str, topics: list[str] | None = None, progress: bool = False) -> dict:
    """{topic: {stamp: (numeric leaves, text leaves)}} for the chosen topics."""
    ts = typestore()
    with _reader(path) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        out: dict = {c.topic: {} for c in conns}
        total, shown = sum(c.msgcount for c in conns), [-5]
        for i, (conn, logtime, raw) in enumerate(reader.messages(connections=conns)):
            msg = bag_storage.decode(ts, path, conn, raw, i, logtime)
            out[conn.topic][_key(msg, logtime)] = _leaves(msg)
            if progress and total > 20000:
                _progress(f"tire-bag: reading {os.path.basename(path)}", i + 1, total, shown)
    return out


def topic_names(path: str) -> dict:
    """{topic: message type} of a bag, from its metadata (checked)."""
    info, problems = bag_storage.metadata(path)
    if problems:
        raise BagError(f"{path}: {problems[0]}")
    return {e["topic_metadata"]["name"]: e["topic_metadata"]["type"]
            for e in info["topics_with_message_count"]}


OUTPUT_TOPIC = re.compile(r"(^|/)wheels/[^/]+/(wrench|contact_wrench|slip)$")


def topics_to_compare(a_path: str, b_path: str, topics: list[str] | None):
    """(compared, only in A, only in B, expected but missing).

    With ``topics``: those, each expected in both bags. Without: the topics both bags hold.
    A topic in one bag only is not compared (the inputs of a recording are not in a replay
    made without --with-inputs), except a node output topic (``.../wheels/<w>/wrench``,
    ``contact_wrench``, ``slip``) when the other bag holds node outputs too: replay and node
    write every wheel's outputs, so a missing one is a regression.
    """
    A, B = topic_names(a_path), topic_names(b_path)
    if topics:
        missing = [t for t in topics if t not in A or t not in B]
        return [t for t in topics if t in A and t in B], [], [], missing
    common = sorted(set(A) & set(B))
    only_a, only_b = sorted(set(A) - set(B)), sorted(set(B) - set(A))

    def outputs(names):
        return [t for t in names if OUTPUT_TOPIC.search(t)]
    missing = []
    if outputs(A) and outputs(B):
        missing = outputs(only_a) + outputs(only_b)
    return common, only_a, only_b, missing


@dataclass
class FieldDiff:
    max_abs: float = 0.0
    sum_sq: float = 0.0
    n: int = 0
    violations: int = 0
    worst_stamp: int = 0

    @property
    def rms(self) -> float:
        return math.sqrt(self.sum_sq / self.n) if self.n else 0.0


@dataclass
class Comparison:
    fields: dict = field(default_factory=dict)     # (topic, field) -> FieldDiff
    missing: dict = field(default_factory=dict)    # topic -> stamps in A not in B
    extra: dict = field(default_factory=dict)      # topic -> stamps in B not in A
    text: dict = field(default_factory=dict)       # topic -> count of string mismatches
    matched: dict = field(default_factory=dict)
    a: dict = field(default_factory=dict)          # the decoded messages compared (read_topics)
    b: dict = field(default_factory=dict)
    compared: list = field(default_factory=list)   # the topics compared
    only_a: list = field(default_factory=list)     # in A only, not compared
    only_b: list = field(default_factory=list)
    missing_topics: list = field(default_factory=list)   # expected in both, absent in one

    def regression(self, allow_missing: bool = False) -> bool:
        if any(d.violations for d in self.fields.values()) or any(self.text.values()):
            return True
        if self.missing_topics:
            return True
        return not allow_missing and (any(self.missing.values()) or any(self.extra.values()))


def compare(a_path: str, b_path: str, topics: list[str] | None = None, atol: float = 1e-9,
            rtol: float = 1e-9, skip=("header.stamp.sec", "header.stamp.nanosec"),
            progress: bool = False) -> Comparison:
    """Match the messages of each compared topic (:func:`topics_to_compare`) by stamp; per
    field the max and RMS difference."""
    compared, only_a, only_b, missing_topics = topics_to_compare(a_path, b_path, topics)
    if not compared and not missing_topics:
        raise BagError(f"{a_path} and {b_path} have no topic in common: nothing to compare")
    A = read_topics(a_path, compared, progress)
    B = read_topics(b_path, compared, progress)
    res = Comparison(a=A, b=B, compared=compared, only_a=only_a, only_b=only_b,
                     missing_topics=missing_topics)
    for topic in compared:
        a, b = A.get(topic, {}), B.get(topic, {})
        res.missing[topic] = sorted(set(a) - set(b))
        res.extra[topic] = sorted(set(b) - set(a))
        common = sorted(set(a) & set(b))
        res.matched[topic] = len(common)
        res.text[topic] = 0
        for stamp in common:
            (na, ta), (nb, tb) = a[stamp], b[stamp]
            res.text[topic] += sum(ta.get(k) != tb.get(k) for k in set(ta) | set(tb))
            for name in set(na) | set(nb):
                if name in skip:
                    continue
                d = res.fields.setdefault((topic, name), FieldDiff())
                if name not in na or name not in nb:
                    d.violations += 1
                    continue
                x, y = na[name], nb[name]
                # NaN in both, or the same infinity, is equal (inf - inf is NaN)
                diff = 0.0 if x == y or (math.isnan(x) and math.isnan(y)) else abs(x - y)
                d.n += 1
                d.sum_sq += diff * diff
                if diff > d.max_abs or math.isnan(diff):
                    d.max_abs, d.worst_stamp = diff, stamp
                # an infinity against anything else (or NaN against a number) is no
                # finite difference: outside every tolerance, rtol |inf| included
                if diff and not (math.isfinite(diff) and diff <= atol + rtol * abs(y)):
                    d.violations += 1
    return res


def plot_worst(comp: Comparison, a_path: str, b_path: str, png: str) -> str | None:
    """Overlay of the channel with the largest difference relative to its range."""
    if not comp.fields:
        return None
    A, B = comp.a, comp.b                       # what compare() decoded: not read again

    def score(item):
        (topic, name), d = item
        vals = [v[0].get(name, 0.0) for v in B.get(topic, {}).values()]
        span = (max(vals) - min(vals)) if vals else 0.0
        return d.max_abs / (span or 1.0)
    (topic, name), _ = max(comp.fields.items(), key=score)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4))
    for label, data, style in (("A " + a_path, A, "-"), ("B " + b_path, B, "--")):
        series = sorted((s, v[0].get(name)) for s, v in data.get(topic, {}).items())
        if series:
            t0 = series[0][0]
            ax.plot([(s - t0) * 1e-9 for s, _ in series], [v for _, v in series], style,
                    label=label)
    ax.set_xlabel("t [s] from the first message")
    ax.set_ylabel(name)
    ax.set_title(f"{topic}: {name} (largest relative difference)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


# --- format check ----------------------------------------------------------------------------
def check(path: str, progress: bool = False) -> list[str]:
    """Problems with ``path`` as a rosbag2 Jazzy bag (empty list: it is fine).

    Checked: metadata.yaml is valid YAML with ``rosbag2_bagfile_information`` version 9 (what
    Jazzy writes) and all its fields of the right kind; storage identifier ``mcap`` or
    ``sqlite3`` and its files present; every topic's serialization format ``cdr`` and
    type_description_hash equal to the Jazzy RIHS01 hash of its type; for mcap, every chunk
    framed, decompressing and matching its CRC; message counts in the metadata equal to the
    messages read; every message decoding with the Jazzy definitions of its topic's type.
    """
    try:
        info, problems = bag_storage.metadata(path)
    except BagError as exc:
        return [str(exc).removeprefix(f"{path}: ")]
    if problems:
        return problems
    if info.get("storage_identifier") == "mcap":
        for rel in info["relative_file_paths"]:
            scan = bag_storage.McapScan(os.path.join(path, rel), keep_messages=False)
            problems += [f"{rel}: {p}" for p in scan.problems]
        if problems:
            return problems
    counts = {e["topic_metadata"]["name"]: e["message_count"]
              for e in info["topics_with_message_count"]}
    ts = typestore()
    try:
        with _reader(path) as reader:
            seen = {c.topic: 0 for c in reader.connections}
            total, shown = sum(c.msgcount for c in reader.connections), [-5]
            for i, (conn, logtime, raw) in enumerate(reader.messages()):
                bag_storage.decode(ts, path, conn, raw, seen[conn.topic], logtime)
                seen[conn.topic] += 1
                if progress and total > 20000:
                    _progress("tire-bag check", i + 1, total, shown)
    except BagError as exc:
        return [str(exc).removeprefix(f"{path}: ")]
    for topic, n in counts.items():
        if seen.get(topic) != n:
            problems.append(f"{topic}: metadata says {n} messages, read {seen.get(topic)}")
    return problems


def info(path: str) -> str:
    """What ``ros2 bag info`` prints about a bag, from its metadata."""
    meta, problems = bag_storage.metadata(path)
    if problems:
        raise BagError(f"{path}: {problems[0]}")
    files = meta["relative_file_paths"]
    size = sum(os.path.getsize(os.path.join(path, f)) for f in files)
    start = meta["starting_time"]["nanoseconds_since_epoch"]
    dur = meta["duration"]["nanoseconds"]

    def when(ns):
        t = time.gmtime(ns // 10**9)
        return f"{time.strftime('%b %d %Y %H:%M:%S', t)}.{ns % 10**9:09d} ({ns / 1e9:.9f})"
    unit = next((u for u, f in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10))
                 if size >= f), "B")
    scale = {"GiB": 2**30, "MiB": 2**20, "KiB": 2**10, "B": 1}[unit]
    topics = meta["topics_with_message_count"]
    width = max((len(e["topic_metadata"]["name"]) for e in topics), default=0)
    lines = [f"Files:             {files[0]}", *[f"                   {f}" for f in files[1:]],
             f"Bag size:          {size / scale:.1f} {unit}",
             f"Storage id:        {meta['storage_identifier']}",
             f"ROS Distro:        {meta.get('ros_distro', 'unknown')}",
             f"Duration:          {dur / 1e9:.9f}s",
             f"Start:             {when(start)}",
             f"End:               {when(start + dur)}",
             f"Messages:          {meta['message_count']}",
             "Topic information: " + ("" if topics else "none")]
    for k, e in enumerate(topics):
        tm = e["topic_metadata"]
        text = (f"Topic: {tm['name']:<{width}} | Type: {tm['type']} | Count: "
                f"{e['message_count']} | Serialization Format: {tm['serialization_format']}")
        if k == 0:
            lines[-1] += text
        else:
            lines.append(" " * 19 + text)
    return "\n".join(lines)


# --- synthetic inputs ------------------------------------------------------------------------
def write_maneuver_inputs(path: str, maneuvers: dict, params, rate_hz: float = 100.0,
                          duration: float = 8.0, fz: float = 8000.0, v_abs: float = 16.6,
                          t0_ns: int = 100_000_000_000, storage: str = "mcap",
                          world_frame: str = "odom") -> int:
    """A bag of wheel states (``wheels/<w>/state``) that drive prescribed slips.

    ``maneuvers``: {wheel: (alpha(t) [rad], kappa(t) [-])}. The wheel centre is lowered so
    that the vertical deflection carries ``fz`` on ``params`` (a TireParameters); stamps
    start at ``t0_ns`` and step by 1 / rate_hz. Returns the number of messages.
    """
    from .. import magic_formula as mf
    from ..kinematics import upright_wheel_state
    ts = typestore()
    re = mf.effective_rolling_radius(mf.Coefficients(params), fz, 0.0)
    height = params.UNLOADED_RADIUS - fz / params.VERTICAL_STIFFNESS
    period = int(round(1e9 / rate_hz))
    n = int(round(duration * rate_hz))
    count = 0
    with _writer(path, storage) as w:
        conns = {wheel: w.add_connection(f"/{STATE.format(wheel)}", "nav_msgs/msg/Odometry",
                                         typestore=ts) for wheel in maneuvers}
        for k in range(n + 1):
            t = k / rate_hz
            stamp = t0_ns + k * period
            for wheel, (alpha, kappa) in maneuvers.items():
                state = upright_wheel_state(v_abs, alpha(t), kappa(t), height, re, x=v_abs * t)
                w.write(conns[wheel], stamp,
                        cdr.encode_odometry(stamp, world_frame, wheel, *state))
                count += 1
    return count
