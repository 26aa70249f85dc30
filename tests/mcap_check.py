"""Independent check of a rolltyre MCAP log with the official readers.

Usage: mcap_check.py RUN.mcap HUB.csv --steps N --frames F [--cut-short]
                     [--surface-points P] [--radius-range LO HI]

Reads the file with the `mcap` package (decoders from `mcap-ros2-support` and
`mcap-protobuf-support`, which decode with the schemas stored in the file, not ours) and checks
the summary and chunk indexes, the message counts per channel against the statistics and the
expected counts, that every message decodes, that log times are monotonic per channel and equal
the simulation time, and that the hub wrench equals hub.csv to its printed precision. The
surface must hold P points (when given) whose distance from the axle lies in [LO, HI] (a 3D
tyre), else within 20 % of their mean (a ring). Exits
non-zero with a message naming what failed (got/expected).
"""
import argparse
import csv
import math
import sys
import tomllib

import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory
from mcap_ros2.decoder import DecoderFactory as Ros2DecoderFactory


def fail(msg):
    print(f"mcap_check: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


ap = argparse.ArgumentParser()
ap.add_argument("mcap")
ap.add_argument("csv")
ap.add_argument("--steps", type=int, required=True)
ap.add_argument("--frames", type=int, required=True)
ap.add_argument("--cut-short", action="store_true")
ap.add_argument("--surface-points", type=int)
ap.add_argument("--radius-range", type=float, nargs=2)
a = ap.parse_args()

rows = list(csv.DictReader(open(a.csv)))
check(len(rows) > 0, "hub.csv has no rows")
steps = a.steps
frames = a.frames

with open(a.mcap, "rb") as f:
    reader = make_reader(f, decoder_factories=[Ros2DecoderFactory(), ProtobufDecoderFactory()])
    summary = reader.get_summary()
    check(summary is not None, "no summary section")
    check(len(summary.chunk_indexes) > 0, "no chunk indexes")
    check(summary.statistics is not None, "no statistics record")
    for ci in summary.chunk_indexes:
        check(ci.compression in ("zstd", "lz4"), f"chunk compression {ci.compression!r}, expected zstd or lz4")
        check(len(ci.message_index_offsets) > 0, "a chunk without message indexes")
    topic_of = {cid: ch.topic for cid, ch in summary.channels.items()}
    expected = {
        "/hub/wrench": steps,
        "/contact/summary": steps,
        "/contact/pressure": steps,
        "/tf": frames,
        "/tyre/surface": frames,
        "/tyre/scene": frames,
    }
    check(sorted(topic_of.values()) == sorted(expected), f"topics {sorted(topic_of.values())}, expected {sorted(expected)}")
    stat_counts = {topic_of[c]: n for c, n in summary.statistics.channel_message_counts.items()}
    for t, n in expected.items():
        check(stat_counts.get(t) == n, f"{t}: statistics count {stat_counts.get(t)}, expected {n}")

    # Metadata and attachment.
    md = {m.name: m.metadata for m in reader.iter_metadata()}
    check("rolltyre" in md, f"no 'rolltyre' metadata record (got {list(md)})")
    md = md["rolltyre"]
    for k in ["program_version", "scenario_toml", "modal_base", "displacement_scale", "cut_short"]:
        check(k in md, f"metadata lacks {k}")
    tomllib.loads(md["scenario_toml"])
    last_t = float(rows[-1]["t_s"])
    if a.cut_short:
        check(md["cut_short"] == "true", f"cut_short = {md['cut_short']}, expected true")
        check(abs(float(md["cut_short_at_s"]) - last_t) < 1e-9, f"cut_short_at_s {md['cut_short_at_s']}, last sample {last_t}")
    else:
        check(md["cut_short"] == "false" and "cut_short_at_s" not in md, f"cut_short metadata on a complete run: {md.get('cut_short')}")
    atts = list(reader.iter_attachments())
    check(any(x.name.endswith(".toml") for x in atts), f"no scenario attachment (got {[x.name for x in atts]})")
    for x in atts:
        tomllib.loads(bytes(x.data).decode())

    # Every message, decoded with the file's own schemas.
    counts = {t: 0 for t in expected}
    last = {}
    wrench_t = []
    wrench = []
    frame_t = []
    tf_x = []
    contact_total = {}
    line_load_total = {}
    spacing = float(md["contact_point_spacing_m"])
    for schema, channel, message, decoded in reader.iter_decoded_messages():
        t = channel.topic
        counts[t] += 1
        check(message.log_time == message.publish_time, f"{t}: publish time {message.publish_time} != log time {message.log_time}")
        check(message.log_time > last.get(t, -1), f"{t}: log time {message.log_time} after {last.get(t)} is not increasing")
        last[t] = message.log_time
        if t == "/hub/wrench":
            check(len(decoded.data) == 6, f"wrench has {len(decoded.data)} values")
            wrench_t.append(message.log_time)
            wrench.append(list(decoded.data))
        elif t == "/contact/summary":
            contact_total[message.log_time] = decoded.data[0]
        elif t == "/contact/pressure":
            line_load_total[message.log_time] = sum(decoded.data) * spacing
        elif t == "/tyre/surface":
            frame_t.append(message.log_time)
            check(decoded.point_stride == 20 and [x.name for x in decoded.fields][:4] == ["x", "y", "z", "u_n"], "surface fields")
            pts = np.frombuffer(bytes(decoded.data), dtype=np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("u_n", "<f4"), ("rgba", "4u1")]))
            if a.surface_points is not None:
                check(len(pts) == a.surface_points, f"surface has {len(pts)} points, expected {a.surface_points}")
            r = np.hypot(pts["x"], pts["y"])
            check(np.all(np.isfinite(r)) and np.all(np.isfinite(pts["z"])) and np.all(np.isfinite(pts["u_n"])), "non-finite surface values")
            if a.radius_range is not None:
                lo, hi = a.radius_range
                check(np.all((r >= lo) & (r <= hi)), f"surface radii {r.min()}..{r.max()} m outside {lo}..{hi} m")
            else:
                check(np.all(np.abs(r - r.mean()) < 0.2 * r.mean()), "surface points are not on a ring")
        elif t == "/tf":
            check(decoded.parent_frame_id == "road" and decoded.child_frame_id == "hub", "tf frames")
            tf_x.append((message.log_time, decoded.translation.x, decoded.translation.z))
        elif t == "/tyre/scene":
            ids = sorted(e.id for e in decoded.entities)
            check(ids == ["contact_forces", "road", "tyre"], f"scene entities {ids}")
    for t, n in expected.items():
        check(counts[t] == n, f"{t}: {counts[t]} messages read, expected {n}")

    # Log time = simulation time, and the wrench equals the CSV to its printed precision (9
    # significant digits: {:.9e}).
    check(len(rows) == steps, f"hub.csv has {len(rows)} rows, expected {steps}")
    for i, (row, t_ns, w) in enumerate(zip(rows, wrench_t, wrench)):
        want_ns = round(float(row["t_s"]) * 1e9)
        check(t_ns == want_ns, f"row {i}: log time {t_ns} ns, CSV t = {row['t_s']} s")
        for k, name in enumerate(["fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"]):
            c = float(row[name])
            check(abs(w[k] - c) <= 5.01e-10 * abs(c) + 1e-300, f"row {i} {name}: MCAP {w[k]!r}, CSV {row[name]}")
    # Contact force = sum of line loads × spacing, at every step (two channels, one quantity).
    for t_ns, total in contact_total.items():
        check(abs(line_load_total[t_ns] - total) <= 1e-9 * max(1.0, abs(total)), f"t = {t_ns} ns: Σ line load × spacing {line_load_total[t_ns]}, contact force {total}")
    # Frames on the step grid, at the frame rate; the hub moves at v.
    rate = float(md["surface_frame_rate_hz"])
    v = float(md["speed_m_per_s"])
    for i, t_ns in enumerate(frame_t):
        want = round((i + 1) / rate * 1e9)
        check(abs(t_ns - want) <= 1, f"frame {i}: log time {t_ns} ns, expected {want} ns")
    for (t0, x0, _), (t1, x1, _) in zip(tf_x, tf_x[1:]):
        check(abs((x1 - x0) - v * (t1 - t0) * 1e-9) < 1e-9, f"tf: hub moved {x1 - x0} m in {(t1 - t0) * 1e-9} s at v = {v}")
    check(all(abs(z - float(md["hub_height_m"])) < 1e-12 for _, _, z in tf_x), "tf: hub height differs from the metadata")

print(f"mcap_check: ok ({sum(counts.values())} messages, {len(summary.chunk_indexes)} chunks)")
