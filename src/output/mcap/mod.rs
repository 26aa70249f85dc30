//! MCAP logs of a rolling run, for Foxglove and Rerun.
//!
//! One file, chunked (1 MiB), zstd-compressed, with message and chunk indexes, statistics and
//! a summary; log time = publish time = simulation time in nanoseconds. Written after the time
//! loop from the run's [`RunResult`], so an interrupted run (SIGINT) is logged up to where it stopped and
//! says so in its metadata (`cut_short = true`, `cut_short_at_s`). The file is written to a
//! temporary sibling and renamed, so a reader never sees a half-written log.
//!
//! Channels (see the README for the layout and the Rerun view of each):
//!
//! | topic | type | rate | content |
//! |---|---|---|---|
//! | [`TOPIC_WRENCH`] | ROS 2 `std_msgs/msg/Float64MultiArray` (CDR) | every step | fx, fy, fz N, mx, my, mz N·m (ISO 8855, tyre on hub) |
//! | [`TOPIC_SUMMARY`] | same | every step | total contact force N, contact length m, points in contact, Newton iterations |
//! | [`TOPIC_PRESSURE`] | same | every step | contact line load per point, N/m (force / point spacing), points in x order |
//! | [`TOPIC_SHEAR`] | same | every step (friction runs) | tangential force per point on the tyre, N, along the road's longitudinal tangent (then the lateral one on 3D bases), points in x order |
//! | [`TOPIC_WHEEL`] | same | every step (friction runs) | wheel speed Ω rad/s (about +z of e1, forward < 0), wheel angle rad, slip ratio, drive torque N·m, the road's moment on the tyre N·m (ISO y) |
//! | [`TOPIC_TF`] | `foxglove.FrameTransform` | frame rate | `road` → `hub` (moving with the rim when `[hub]` is not fixed), and then `hub` → `wheel` (the rim turned by the wheel angle: Ω t, or the free wheel's ∫Ω dt) |
//! | [`TOPIC_SURFACE`] | `foxglove.PointCloud` | frame rate | nodes at deformed geometry + scale·u (frame `hub`), field `u_n` (outward normal displacement, m) and an RGBA colour of it |
//! | [`TOPIC_SCENE`] | `foxglove.SceneUpdate` | frame rate | the tyre's circumferential lines, contact-force arrows (frame `hub`), the road profile under the tyre (frame `road`) |
//!
//! Frames: `hub` has the model axes e1 (x forward, y up, z along the axle to the right);
//! `road` is z-up (X along the road coordinate s, Y left, Z up, heights as in the road file),
//! so the hub frame is the road frame translated to (s₀ + v t, −road_offset, hub height) and
//! turned +90° about X.

mod cdr;

use super::OutputError;
use crate::contact::result::RunResult;
use crate::modal_base::DofKind;
use foxglove::messages::{
    line_primitive, packed_element_field::NumericType, ArrowPrimitive, Color, FrameTransform, LinePrimitive,
    PackedElementField, Point3, PointCloud, Pose, Quaternion, SceneEntity, SceneUpdate, Timestamp, Vector3,
};
use foxglove::Encode;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::Path;

pub use cdr::{float64_multi_array, FLOAT64_MULTI_ARRAY, FLOAT64_MULTI_ARRAY_MSG};

pub const TOPIC_WRENCH: &str = "/hub/wrench";
pub const TOPIC_SUMMARY: &str = "/contact/summary";
pub const TOPIC_PRESSURE: &str = "/contact/pressure";
pub const TOPIC_SHEAR: &str = "/contact/shear";
pub const TOPIC_WHEEL: &str = "/wheel/spin";
pub const TOPIC_TF: &str = "/tf";
pub const TOPIC_SURFACE: &str = "/tyre/surface";
pub const TOPIC_SCENE: &str = "/tyre/scene";

/// Labels of the array channels (the dimension label of each message says the same).
pub const WRENCH_LABEL: &str = "fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm";
pub const SUMMARY_LABEL: &str = "contact_force_n,contact_length_m,points_in_contact,newton_iterations";
pub const PRESSURE_LABEL: &str = "line_load_n_per_m";
pub const SHEAR_LABEL: &str = "shear_longitudinal_n";
pub const SHEAR_LABEL_3D: &str = "shear_longitudinal_n,shear_lateral_n";
pub const WHEEL_LABEL: &str = crate::output::hub::WHEEL_HEADER;

/// Surface frame rate when the scenario asks for none (`output.frame_rate_hz = 0`).
pub const DEFAULT_FRAME_RATE_HZ: f64 = 250.0;
/// Length of a contact-force arrow per newton, m/N.
pub const ARROW_M_PER_N: f64 = 5e-4;
/// MCAP chunk size, bytes (before compression).
pub const CHUNK_BYTES: u64 = 1 << 20;

/// What goes into the log besides the run.
#[derive(Debug, Clone, Default)]
pub struct McapOptions {
    /// Scale on u = Φη for the drawn surface (1 = true size).
    pub displacement_scale: f64,
    /// The scenario file as the user gave it (name, bytes), attached as is; `None` attaches
    /// the effective scenario text as `scenario.toml`.
    pub scenario_file: Option<(String, Vec<u8>)>,
}

/// What was written.
#[derive(Debug, Clone)]
pub struct McapStats {
    pub bytes: u64,
    pub messages: u64,
    /// Messages per topic.
    pub per_topic: Vec<(String, u64)>,
    /// Message payload bytes before compression.
    pub payload_bytes: u64,
}

fn io_err(e: ::mcap::McapError) -> std::io::Error {
    std::io::Error::other(e)
}

/// Write the log of the run to `path`, atomically.
pub fn write_mcap(path: &Path, run: &RunResult, opts: &McapOptions) -> Result<McapStats, OutputError> {
    let mut stats = None;
    crate::files::atomic::atomic_write_with(path, |w| {
        stats = Some(write_mcap_to(&mut *w, run, opts)?);
        w.flush()
    })
    .map_err(OutputError::io(path))?;
    Ok(stats.expect("filled on success"))
}

/// An open log: channel ids, sequence numbers, counts and one reused encoding buffer.
struct Log<W: Write + Seek> {
    w: ::mcap::Writer<W>,
    topics: Vec<String>,
    seq: Vec<u32>,
    buf: Vec<u8>,
    payload: u64,
}

impl<W: Write + Seek> Log<W> {
    fn channel(&mut self, topic: &str, schema: (&str, &str, &[u8]), message_encoding: &str, meta: &[(&str, &str)]) -> std::io::Result<u16> {
        let sid = self.w.add_schema(schema.0, schema.1, schema.2).map_err(io_err)?;
        let meta: BTreeMap<String, String> = meta.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        let id = self.w.add_channel(sid, topic, message_encoding, &meta).map_err(io_err)?;
        // Sequence numbers and topics indexed by channel id (the writer numbers them from 1).
        if self.seq.len() <= id as usize {
            self.seq.resize(id as usize + 1, 0);
            self.topics.resize(id as usize + 1, String::new());
        }
        self.topics[id as usize] = topic.to_string();
        Ok(id)
    }
    fn proto_channel<T: Encode>(&mut self, topic: &str, meta: &[(&str, &str)]) -> std::io::Result<u16> {
        let s = T::get_schema().expect("foxglove types carry their schema");
        self.channel(topic, (&s.name, &s.encoding, &s.data), &T::get_message_encoding(), meta)
    }
    fn write_buf(&mut self, ch: u16, t_ns: u64) -> std::io::Result<()> {
        let seq = &mut self.seq[ch as usize];
        *seq += 1;
        let h = ::mcap::records::MessageHeader { channel_id: ch, sequence: *seq, log_time: t_ns, publish_time: t_ns };
        self.payload += self.buf.len() as u64;
        self.w.write_to_known_channel(&h, &self.buf).map_err(io_err)
    }
    fn array(&mut self, ch: u16, t_ns: u64, label: &str, data: &[f64]) -> std::io::Result<()> {
        self.buf = float64_multi_array(std::mem::take(&mut self.buf), label, data);
        self.write_buf(ch, t_ns)
    }
    fn proto<T: Encode>(&mut self, ch: u16, t_ns: u64, msg: &T) -> std::io::Result<()> {
        self.buf.clear();
        msg.encode(&mut self.buf).map_err(|e| std::io::Error::other(e.to_string()))?;
        self.write_buf(ch, t_ns)
    }
}

/// Simulation time to log time, ns.
pub fn time_ns(t_s: f64) -> u64 {
    (t_s * 1e9).round().max(0.0) as u64
}

fn stamp(t_ns: u64) -> Option<Timestamp> {
    Some(Timestamp::new((t_ns / 1_000_000_000) as u32, (t_ns % 1_000_000_000) as u32))
}

fn v3(p: [f64; 3]) -> Option<Vector3> {
    Some(Vector3 { x: p[0], y: p[1], z: p[2] })
}

/// Quaternion of a rotation by `angle` about the unit `axis`.
fn quat(axis: [f64; 3], angle: f64) -> Option<Quaternion> {
    let (s, c) = (0.5 * angle).sin_cos();
    Some(Quaternion { x: s * axis[0], y: s * axis[1], z: s * axis[2], w: c })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

/// Blue (inward) – white – red (outward) for u_n / u_max in [−1, 1].
fn diverging(x: f64) -> [u8; 3] {
    let x = x.clamp(-1.0, 1.0);
    let (r, g, b) = if x >= 0.0 { (1.0, 1.0 - x, 1.0 - x) } else { (1.0 + x, 1.0 + x, 1.0) };
    [(255.0 * r).round() as u8, (255.0 * g).round() as u8, (255.0 * b).round() as u8]
}

/// Per-node displacement u (e1, m) and outward normal displacement u_n of one frame.
fn node_displacements(base: &crate::modal_base::ModalBase, eta: &[f64], dof_map: &[[Option<usize>; 7]], u_dof: &mut [f64], disp: &mut [[f64; 3]], u_n: &mut [f64]) {
    base.displacement_into(eta, u_dof);
    for (node, map) in dof_map.iter().enumerate() {
        let p = base.nodes_undeformed[node];
        let r = (p[0] * p[0] + p[1] * p[1]).sqrt().max(f64::MIN_POSITIVE);
        let n = [p[0] / r, p[1] / r];
        let get = |k: DofKind| map[k.code() as usize].map(|d| u_dof[d]).unwrap_or(0.0);
        let radial = get(DofKind::Radial);
        let d = [get(DofKind::Ux) + radial * n[0], get(DofKind::Uy) + radial * n[1], get(DofKind::Uz)];
        disp[node] = d;
        u_n[node] = d[0] * n[0] + d[1] * n[1];
    }
}

/// Write the log of the run to any seekable writer (the bench writes to memory).
pub fn write_mcap_to<W: Write + Seek>(w: W, run: &RunResult, opts: &McapOptions) -> std::io::Result<McapStats> {
    let (sc, base, out) = (run.scenario, run.base, run.output);
    let options = ::mcap::WriteOptions::new()
        .compression(Some(::mcap::Compression::Zstd))
        .chunk_size(Some(CHUNK_BYTES))
        .profile("")
        .library(format!("rolltyre {} (mcap crate)", env!("CARGO_PKG_VERSION")));
    let mut log = Log { w: options.create(w).map_err(io_err)?, topics: Vec::new(), seq: Vec::new(), buf: Vec::new(), payload: 0 };

    // Metadata and the scenario attachment come first (outside the chunks).
    let simulated_s = out.records.last().map(|r| r.t_s).unwrap_or(0.0);
    let frame_rate_hz = match &out.frames {
        Some(f) if f.t_s.len() >= 2 => 1.0 / (f.t_s[1] - f.t_s[0]),
        _ => sc.output.frame_rate_hz,
    };
    let fmin = base.omega_rad_per_s.iter().cloned().fold(f64::INFINITY, f64::min) / std::f64::consts::TAU;
    let fmax = base.omega_rad_per_s.iter().cloned().fold(0.0, f64::max) / std::f64::consts::TAU;
    let mut md: BTreeMap<String, String> = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        md.insert(k.to_string(), v);
    };
    put("program", "rolltyre".into());
    put("program_version", env!("CARGO_PKG_VERSION").into());
    put("scenario_source", sc.source.display().to_string());
    put("scenario_toml", sc.text.clone());
    put(
        "modal_base",
        format!(
            "{}: {}; {} nodes, {} DOF, {} modes {:.3}–{:.3} Hz, rolling radius {} m",
            base.name,
            base.description,
            base.nodes.len(),
            base.n_dofs(),
            base.n_modes(),
            fmin,
            fmax,
            base.rolling_radius_m
        ),
    );
    put("displacement_scale", format!("{}", opts.displacement_scale));
    put("arrow_scale_m_per_n", format!("{ARROW_M_PER_N}"));
    put("sample_rate_hz", format!("{}", sc.sample_rate_hz));
    put("surface_frame_rate_hz", format!("{frame_rate_hz}"));
    put("speed_m_per_s", format!("{}", run.speed_m_per_s));
    put("spin_rad_per_s", format!("{}", run.omega_rad_per_s));
    put("hub_height_m", format!("{}", run.statics.hub_height_m));
    put("contact_point_spacing_m", format!("{}", run.points.spacing_m));
    put("road_start_m", format!("{}", run.s0_m));
    put("duration_s", format!("{}", sc.duration_s));
    put("simulated_s", format!("{simulated_s}"));
    put("steps", format!("{}", out.records.len()));
    put("cut_short", format!("{}", out.cut_short_at_s.is_some()));
    if let Some(msg) = &out.stopped_by {
        put("stopped_by", msg.clone());
    }
    if let Some(t) = out.cut_short_at_s {
        put("cut_short_at_s", format!("{t}"));
    }
    log.w.write_metadata(&::mcap::records::Metadata { name: "rolltyre".into(), metadata: md }).map_err(io_err)?;
    let (att_name, att_data): (String, Cow<[u8]>) = match &opts.scenario_file {
        Some((n, d)) => (n.clone(), Cow::Borrowed(d)),
        None => ("scenario.toml".into(), Cow::Borrowed(sc.text.as_bytes())),
    };
    log.w
        .attach(&::mcap::Attachment { log_time: 0, create_time: 0, name: att_name, media_type: "application/toml".into(), data: att_data })
        .map_err(io_err)?;

    // Channels.
    let ros = (FLOAT64_MULTI_ARRAY, "ros2msg", FLOAT64_MULTI_ARRAY_MSG.as_bytes());
    let ch_wrench = log.channel(TOPIC_WRENCH, ros, "cdr", &[("fields", WRENCH_LABEL), ("axes", "ISO 8855, force and moment of the tyre on the hub")])?;
    let ch_summary = log.channel(TOPIC_SUMMARY, ros, "cdr", &[("fields", SUMMARY_LABEL)])?;
    let ch_pressure = log.channel(TOPIC_PRESSURE, ros, "cdr", &[("fields", PRESSURE_LABEL), ("order", "contact points by increasing x (rear to front)")])?;
    let nc_shear = run.points.len();
    let shear_nt = if nc_shear > 0 && !out.records.is_empty() { out.shear.len() / (out.records.len() * nc_shear) } else { 0 };
    let shear_label = if shear_nt == 2 { SHEAR_LABEL_3D } else { SHEAR_LABEL };
    let ch_shear = if shear_nt > 0 {
        Some(log.channel(TOPIC_SHEAR, ros, "cdr", &[("fields", shear_label), ("order", "contact points by increasing x (rear to front); longitudinal block, then lateral"), ("unit", "N, force of the road on the tyre along the road's tangents")])?)
    } else {
        None
    };
    let mut shear_buf = vec![0.0; shear_nt * nc_shear];
    let ch_wheel = if out.records.iter().any(|r| r.wheel.is_some()) {
        Some(log.channel(TOPIC_WHEEL, ros, "cdr", &[("fields", WHEEL_LABEL), ("axes", "spin about +z of the model frame e1 (forward rolling < 0); moment about ISO 8855 y")])?)
    } else {
        None
    };
    let frames = out.frames.as_ref().filter(|f| !f.t_s.is_empty());
    let chans = if frames.is_some() {
        Some((
            log.proto_channel::<FrameTransform>(TOPIC_TF, &[])?,
            log.proto_channel::<PointCloud>(TOPIC_SURFACE, &[("frame", "hub"), ("u_n", "outward normal displacement, m")])?,
            log.proto_channel::<SceneUpdate>(TOPIC_SCENE, &[])?,
        ))
    } else {
        None
    };

    // Surface displacements of every frame (first, for one colour scale over the run).
    let nn = base.nodes.len();
    let dof_map = base.dof_map();
    let (mut disp, mut u_n) = (Vec::new(), Vec::new());
    if let Some(fr) = frames {
        let m = base.n_modes();
        let nf = fr.t_s.len();
        let mut u_dof = vec![0.0; base.n_dofs()];
        disp = vec![[0.0; 3]; nf * nn];
        u_n = vec![0.0; nf * nn];
        for f in 0..nf {
            node_displacements(base, &fr.eta[f * m..(f + 1) * m], &dof_map, &mut u_dof, &mut disp[f * nn..(f + 1) * nn], &mut u_n[f * nn..(f + 1) * nn]);
        }
    }
    let u_max = u_n.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-12);

    let nc = run.points.len();
    let mut order: Vec<usize> = (0..nc).collect();
    order.sort_by(|&a, &b| run.points.x_m[a].total_cmp(&run.points.x_m[b]));
    let mut line_load = vec![0.0; nc];
    let mut next_frame = 0usize;
    let scale = opts.displacement_scale;
    let e1_to_road = quat([1.0, 0.0, 0.0], std::f64::consts::FRAC_PI_2);
    let arrow_up = quat([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_2);
    let mut cloud = Vec::with_capacity(nn * 20);
    for (n, r) in out.records.iter().enumerate() {
        let t_ns = time_ns(r.t_s);
        log.array(ch_wrench, t_ns, WRENCH_LABEL, &r.wrench)?;
        let summary = [r.contact_force_n, r.contact_length_m, r.points_in_contact as f64, r.newton_iterations as f64];
        log.array(ch_summary, t_ns, SUMMARY_LABEL, &summary)?;
        let f = &out.forces[n * nc..(n + 1) * nc];
        for (j, &i) in order.iter().enumerate() {
            line_load[j] = f[i] / run.points.spacing_m;
        }
        log.array(ch_pressure, t_ns, PRESSURE_LABEL, &line_load)?;
        if let Some(ch) = ch_shear {
            let sh = &out.shear[n * shear_nt * nc..(n + 1) * shear_nt * nc];
            for c in 0..shear_nt {
                for (j, &i) in order.iter().enumerate() {
                    shear_buf[c * nc + j] = sh[c * nc + i];
                }
            }
            log.array(ch, t_ns, shear_label, &shear_buf)?;
        }
        if let (Some(ch), Some(w)) = (ch_wheel, r.wheel) {
            log.array(ch, t_ns, WHEEL_LABEL, &w.fields())?;
        }

        let (Some(fr), Some((ch_tf, ch_surface, ch_scene))) = (frames, chans) else { continue };
        if next_frame >= fr.t_s.len() || time_ns(fr.t_s[next_frame]) != t_ns {
            continue;
        }
        let k = next_frame;
        next_frame += 1;
        let ts = stamp(t_ns);
        // The hub frame moves with the rim when the hub is not fixed.
        let (dx, dy) = r.hub.map(|h| (h.x_m, h.y_m)).unwrap_or((0.0, 0.0));
        let s_hub = run.s0_m + run.speed_m_per_s * r.t_s + dx;
        let hub = run.statics.hub_height_m + dy;
        log.proto(
            ch_tf,
            t_ns,
            &FrameTransform {
                timestamp: ts,
                parent_frame_id: "road".into(),
                child_frame_id: "hub".into(),
                translation: v3([s_hub, -sc.road_offset_m, hub]),
                rotation: e1_to_road,
            },
        )?;
        if r.hub.is_some() {
            // The wheel frame turns with the rim about the axle (e1 +z) by the wheel angle Ω t.
            let q = crate::wheel::pose::wheel_in_hub(r.wheel.map(|w| w.angle_rad).unwrap_or(run.omega_rad_per_s * r.t_s));
            log.proto(
                ch_tf,
                t_ns,
                &FrameTransform {
                    timestamp: stamp(t_ns),
                    parent_frame_id: "hub".into(),
                    child_frame_id: "wheel".into(),
                    translation: v3([0.0, 0.0, 0.0]),
                    rotation: Some(Quaternion { x: q.i, y: q.j, z: q.k, w: q.w }),
                },
            )?;
        }
        // Point cloud: x, y, z, u_n as f32, then RGBA.
        let d = &disp[k * nn..(k + 1) * nn];
        let un = &u_n[k * nn..(k + 1) * nn];
        let pos = |i: usize| {
            let p = base.nodes[i];
            [p[0] + scale * d[i][0], p[1] + scale * d[i][1], p[2] + scale * d[i][2]]
        };
        cloud.clear();
        for i in 0..nn {
            let p = pos(i);
            for v in [p[0], p[1], p[2], un[i]] {
                cloud.extend_from_slice(&(v as f32).to_le_bytes());
            }
            let c = diverging(un[i] / u_max);
            cloud.extend_from_slice(&[c[0], c[1], c[2], 255]);
        }
        let field = |name: &str, offset: u32, ty: NumericType| PackedElementField { name: name.into(), offset, r#type: ty as i32 };
        log.proto(
            ch_surface,
            t_ns,
            &PointCloud {
                timestamp: ts,
                frame_id: "hub".into(),
                pose: Some(Pose { position: v3([0.0; 3]), orientation: quat([0.0, 0.0, 1.0], 0.0) }),
                point_stride: 20,
                fields: vec![
                    field("x", 0, NumericType::Float32),
                    field("y", 4, NumericType::Float32),
                    field("z", 8, NumericType::Float32),
                    field("u_n", 12, NumericType::Float32),
                    field("red", 16, NumericType::Uint8),
                    field("green", 17, NumericType::Uint8),
                    field("blue", 18, NumericType::Uint8),
                    field("alpha", 19, NumericType::Uint8),
                ],
                data: foxglove::bytes::Bytes::copy_from_slice(&cloud),
            },
        )?;
        // Scene: the tyre's lines, the contact-force arrows, the road under the tyre.
        let identity = Some(Pose { position: v3([0.0; 3]), orientation: quat([0.0, 0.0, 1.0], 0.0) });
        let lines = base
            .lines
            .iter()
            .map(|l| LinePrimitive {
                r#type: line_primitive::Type::LineLoop as i32,
                pose: identity,
                thickness: 3.0,
                scale_invariant: true,
                points: l.nodes.iter().map(|&i| pos(i)).map(|p| Point3 { x: p[0], y: p[1], z: p[2] }).collect(),
                color: color(0.15, 0.15, 0.15, 1.0),
                colors: Vec::new(),
                indices: Vec::new(),
            })
            .collect();
        let arrows = (0..nc)
            .filter(|&i| f[i] > 0.0)
            .map(|i| {
                let node = run.points.nodes[i];
                let p = pos(node);
                let len = (f[i] * ARROW_M_PER_N).max(1e-6);
                let head = (0.3 * len).min(0.01);
                ArrowPrimitive {
                    // Points up (+y), its tip on the tyre: the force of the road on the tyre.
                    pose: Some(Pose { position: v3([p[0], p[1] - len, p[2]]), orientation: arrow_up }),
                    shaft_length: len - head,
                    shaft_diameter: 0.002,
                    head_length: head,
                    head_diameter: 0.005,
                    color: color(0.85, 0.1, 0.1, 1.0),
                }
            })
            .collect();
        let half = base.rolling_radius_m;
        let (r0, r1) = run.road.s_range_m();
        let ns = 121;
        let road_pts = (0..ns)
            .map(|j| {
                let s = (s_hub - half + 2.0 * half * j as f64 / (ns - 1) as f64).clamp(r0, r1);
                Point3 { x: s, y: -sc.road_offset_m, z: run.road.height_m(s, sc.road_offset_m) }
            })
            .collect();
        let entity = |id: &str, frame: &str| SceneEntity { timestamp: ts, frame_id: frame.into(), id: id.into(), frame_locked: true, ..Default::default() };
        let scene = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![
                SceneEntity { lines, ..entity("tyre", "hub") },
                SceneEntity { arrows, ..entity("contact_forces", "hub") },
                SceneEntity {
                    lines: vec![LinePrimitive {
                        r#type: line_primitive::Type::LineStrip as i32,
                        pose: identity,
                        thickness: 4.0,
                        scale_invariant: true,
                        points: road_pts,
                        color: color(0.45, 0.3, 0.15, 1.0),
                        colors: Vec::new(),
                        indices: Vec::new(),
                    }],
                    ..entity("road", "road")
                },
            ],
        };
        log.proto(ch_scene, t_ns, &scene)?;
    }
    let Log { mut w, topics, seq, payload, .. } = log;
    w.finish().map_err(io_err)?;
    let bytes = w.into_inner().stream_position()?;
    let per_topic: Vec<(String, u64)> =
        topics.into_iter().zip(seq.iter().map(|&s| s as u64)).filter(|(t, _)| !t.is_empty()).collect();
    let messages = per_topic.iter().map(|p| p.1).sum();
    Ok(McapStats { bytes, messages, per_topic, payload_bytes: payload })
}
