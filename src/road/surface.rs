//! The road the contact stage queries: a 2D profile or a 3D (s, z) grid.
//!
//! Both are piecewise linear between samples: linear in `s` for a profile, bilinear in
//! `(s, z)` for a grid,
//! $$ h(s,z) = (1-f_s)(1-f_z)\,h_{i,j} + f_s(1-f_z)\,h_{i+1,j} + (1-f_s)f_z\,h_{i,j+1} + f_s f_z\,h_{i+1,j+1}. $$
//! Queries do not allocate. Outside the sampled range the end value is held (the coordinate
//! is clamped), except where a [`Border`] mode from an OpenCRG file says otherwise; the contact
//! stage checks `s_range_m()` before rolling.

use super::axis::{locate_uniform, Axis};
use super::mesh::MeshRoad;

/// What a grid returns beyond its sampled range along one axis (OpenCRG `BORDER_MODE_U/V`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Border {
    /// Hold the end value (plus `offset_m`): OpenCRG mode 2, our default. Mode 0 ("return
    /// NaN") is also read as this: the contact stage must never see NaN; it checks the range.
    Keep { offset_m: f64 },
    /// Return `offset_m` beyond the border (mode 1, "set zero").
    Zero { offset_m: f64 },
    /// Repeat the grid periodically (mode 3).
    Repeat,
}

impl Default for Border {
    fn default() -> Self {
        Border::Keep { offset_m: 0.0 }
    }
}

/// How a contact point samples the road over its footprint (see [`Road::footprint_height_m`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FootprintMode {
    /// The height at the point itself.
    Point,
    /// The mean height over the footprint rectangle (exact for the piecewise-linear road).
    Average,
    /// The maximum height over the footprint: what a rigid tread element resting on the road
    /// touches first (exact for the piecewise-linear road).
    Envelope,
}

/// A longitudinal profile: the same height across the whole width.
#[derive(Debug, Clone)]
pub struct Profile {
    pub s: Axis,
    pub height_m: Vec<f64>,
    /// `∫ h ds` of the piecewise-linear profile from the first node to each node, m²: makes
    /// the footprint average an O(1) query (see [`Profile::mean_m`]).
    cumulative_m2: Vec<f64>,
}

/// A 3D surface on a regular or rectilinear (s, z) grid; `height_m[i * nz + j]` is the height at
/// `(s_i, z_j)`; `z` increases to the right (DESIGN.md frame).
#[derive(Debug, Clone)]
pub struct Surface {
    pub s: Axis,
    pub z: Axis,
    pub height_m: Vec<f64>,
    pub border_s: Border,
    pub border_z: Border,
}

/// The sampled shape of a road.
#[derive(Debug, Clone)]
pub enum Geometry {
    Profile(Profile),
    Surface(Surface),
    /// A triangle mesh (OBJ, `.rdf` 3D shell): heights and normals of its top surface.
    Mesh(Box<MeshRoad>),
}

/// Where a query falls along one axis after applying the border mode: a cell and fraction, or
/// a constant.
enum Loc {
    Cell(usize, f64),
    Const(f64),
}

#[inline]
fn place(axis: &Axis, border: Border, x: f64) -> (Loc, f64) {
    let (lo, hi) = (axis.first(), axis.last());
    if x >= lo && x <= hi {
        let (i, f) = axis.locate(x);
        return (Loc::Cell(i, f), 0.0);
    }
    match border {
        Border::Keep { offset_m } => {
            let (i, f) = axis.locate(x);
            (Loc::Cell(i, f), offset_m)
        }
        Border::Zero { offset_m } => (Loc::Const(offset_m), 0.0),
        Border::Repeat => {
            let len = hi - lo;
            let mut y = (x - lo) % len;
            if y < 0.0 {
                y += len;
            }
            let (i, f) = axis.locate(lo + y);
            (Loc::Cell(i, f), 0.0)
        }
    }
}

impl Profile {
    /// A profile from its axis and heights (same length, at least two nodes).
    pub fn new(s: Axis, height_m: Vec<f64>) -> Profile {
        let mut cumulative_m2 = Vec::with_capacity(height_m.len());
        let mut acc = 0.0;
        cumulative_m2.push(0.0);
        for i in 1..height_m.len() {
            acc += 0.5 * (height_m[i - 1] + height_m[i]) * s.cell_width(i - 1);
            cumulative_m2.push(acc);
        }
        Profile { s, height_m, cumulative_m2 }
    }

    /// Mean height over `[a, b]` clamped to the axis (the height at `a` when that is empty),
    /// exact for the piecewise-linear profile: the two partial cells at the ends plus the whole
    /// cells between, summed directly when there are few (the footprint of a contact point
    /// spans a handful) and from the cumulative integral when there are many. The trapezoid
    /// rule over the breakpoints ([`Axis::for_each_break`]) is the oracle it is tested against.
    #[inline]
    pub fn mean_m(&self, a: f64, b: f64) -> f64 {
        match self.s {
            // The axis matched once (the contact step's query on a generated road).
            Axis::Uniform { first, step, n } => self.mean_by(a, b, self.s.last(), |x| locate_uniform(x, first, step, n), |_| step),
            _ => self.mean_by(a, b, self.s.last(), |x| self.s.locate(x), |i| self.s.cell_width(i)),
        }
    }

    /// [`Profile::mean_m`] with the axis's cell lookup and widths given (the same operations in
    /// the same order on either axis, so the same bits), `hi` its last node.
    #[inline(always)]
    fn mean_by(&self, a: f64, b: f64, hi: f64, locate: impl Fn(f64) -> (usize, f64), width: impl Fn(usize) -> f64) -> f64 {
        let lo = self.s.first();
        let (a, b) = (a.clamp(lo, hi), b.clamp(lo, hi));
        let h = &self.height_m;
        let at = |i: usize, f: f64| h[i] + f * (h[i + 1] - h[i]);
        let (ia, fa) = locate(a);
        if !(b > a) {
            // The height at a.
            return at(ia, fa);
        }
        let (ib, fb) = locate(b);
        if ia == ib {
            return 0.5 * (at(ia, fa) + at(ib, fb));
        }
        // [a, node ia+1] and [node ib, b].
        let mut sum = 0.5 * (at(ia, fa) + h[ia + 1]) * (1.0 - fa) * width(ia) + 0.5 * (h[ib] + at(ib, fb)) * fb * width(ib);
        if ib - ia > 64 {
            sum += self.cumulative_m2[ib] - self.cumulative_m2[ia + 1];
        } else {
            for i in ia + 1..ib {
                sum += 0.5 * (h[i] + h[i + 1]) * width(i);
            }
        }
        sum / (b - a)
    }

    #[inline]
    pub fn height_m(&self, s_m: f64) -> f64 {
        let (i, f) = self.s.locate(s_m);
        let h = &self.height_m;
        h[i] + f * (h[i + 1] - h[i])
    }

    #[inline]
    pub fn slope(&self, s_m: f64) -> f64 {
        if s_m < self.s.first() || s_m > self.s.last() {
            return 0.0;
        }
        let (i, _) = self.s.locate(s_m);
        (self.height_m[i + 1] - self.height_m[i]) / self.s.cell_width(i)
    }
}

impl Surface {
    #[inline]
    pub fn height_m(&self, s_m: f64, z_m: f64) -> f64 {
        let (ls, off_s) = place(&self.s, self.border_s, s_m);
        let (i, fs) = match ls {
            Loc::Cell(i, f) => (i, f),
            Loc::Const(c) => return c,
        };
        let (lz, off_z) = place(&self.z, self.border_z, z_m);
        let (j, fz) = match lz {
            Loc::Cell(j, f) => (j, f),
            Loc::Const(c) => return c,
        };
        let nz = self.z.len();
        let h = &self.height_m;
        let r0 = i * nz + j;
        let r1 = r0 + nz;
        let a = h[r0] + fz * (h[r0 + 1] - h[r0]);
        let b = h[r1] + fz * (h[r1 + 1] - h[r1]);
        a + fs * (b - a) + off_s + off_z
    }

    /// (∂h/∂s, ∂h/∂z) of the bilinear interpolant; zero along an axis outside its range.
    #[inline]
    pub fn slope(&self, s_m: f64, z_m: f64) -> [f64; 2] {
        let (i, fs) = self.s.locate(s_m);
        let (j, fz) = self.z.locate(z_m);
        let nz = self.z.len();
        let h = &self.height_m;
        let r0 = i * nz + j;
        let r1 = r0 + nz;
        let inside_s = s_m >= self.s.first() && s_m <= self.s.last();
        let inside_z = z_m >= self.z.first() && z_m <= self.z.last();
        let ds = if inside_s {
            let d0 = h[r1] - h[r0];
            let d1 = h[r1 + 1] - h[r0 + 1];
            (d0 + fz * (d1 - d0)) / self.s.cell_width(i)
        } else {
            0.0
        };
        let dz = if inside_z {
            let d0 = h[r0 + 1] - h[r0];
            let d1 = h[r1 + 1] - h[r1];
            (d0 + fs * (d1 - d0)) / self.z.cell_width(j)
        } else {
            0.0
        };
        [ds, dz]
    }
}

impl Geometry {
    /// Height of the road surface (m, +y up) at road coordinate `s_m` (m from the start of the
    /// road) and lateral offset `z_m` (m, +z to the right of the centre line). Allocation-free.
    #[inline]
    pub fn height_m(&self, s_m: f64, z_m: f64) -> f64 {
        match self {
            Geometry::Profile(p) => p.height_m(s_m),
            Geometry::Surface(g) => g.height_m(s_m, z_m),
            Geometry::Mesh(m) => m.height_m(s_m, z_m),
        }
    }

    /// `[∂h/∂s, ∂h/∂z]` (m/m). At a node the cell on its positive side is used.
    #[inline]
    pub fn slope(&self, s_m: f64, z_m: f64) -> [f64; 2] {
        match self {
            Geometry::Profile(p) => [p.slope(s_m), 0.0],
            Geometry::Surface(g) => g.slope(s_m, z_m),
            Geometry::Mesh(m) => m.slope(s_m, z_m),
        }
    }

    /// Unit outward normal of the surface `y = h(s, z)` in model-frame components (x, y, z),
    /// with s along x: `(−∂h/∂s, 1, −∂h/∂z) / ‖·‖`.
    #[inline]
    pub fn normal(&self, s_m: f64, z_m: f64) -> [f64; 3] {
        if let Geometry::Mesh(m) = self {
            return m.normal(s_m, z_m);
        }
        let [a, b] = self.slope(s_m, z_m);
        let n = (1.0 + a * a + b * b).sqrt();
        [-a / n, 1.0 / n, -b / n]
    }

    /// The sampled s range (m). Since readers map the first sample to s = 0 this is (0, length)
    /// for files; composed roads start at 0 too.
    pub fn s_range_m(&self) -> (f64, f64) {
        match self {
            Geometry::Mesh(m) => m.s_range_m(),
            _ => {
                let ax = self.s_axis().expect("grids have an s axis");
                (ax.first(), ax.last())
            }
        }
    }

    /// The sampled lateral range (m), `None` for a 2D profile (valid at any z).
    pub fn z_range_m(&self) -> Option<(f64, f64)> {
        match self {
            Geometry::Profile(_) => None,
            Geometry::Surface(g) => Some((g.z.first(), g.z.last())),
            Geometry::Mesh(m) => Some(m.z_range_m()),
        }
    }

    /// Mean sample spacing along s (m); for a mesh, its s range over its vertex count.
    pub fn spacing_m(&self) -> f64 {
        match self {
            Geometry::Mesh(m) => m.spacing_m(),
            _ => self.s_axis().expect("grids have an s axis").mean_step(),
        }
    }

    /// Mean lateral spacing (m), `None` for a profile.
    pub fn lateral_spacing_m(&self) -> Option<f64> {
        match self {
            Geometry::Profile(_) | Geometry::Mesh(_) => None,
            Geometry::Surface(g) => Some(g.z.mean_step()),
        }
    }

    /// The s axis of a grid (`None` for a mesh).
    pub fn s_axis(&self) -> Option<&Axis> {
        match self {
            Geometry::Profile(p) => Some(&p.s),
            Geometry::Surface(g) => Some(&g.s),
            Geometry::Mesh(_) => None,
        }
    }

    /// One line: kind, size, ranges.
    pub fn describe(&self) -> String {
        let (s0, s1) = self.s_range_m();
        match self {
            Geometry::Profile(p) => format!(
                "2D profile: {} samples, s {:.4}..{:.4} m, spacing {:.6} m{}",
                p.height_m.len(),
                s0,
                s1,
                self.spacing_m(),
                if matches!(p.s, Axis::Nodes(_)) { " (non-uniform)" } else { "" }
            ),
            Geometry::Surface(g) => format!(
                "3D surface: {} x {} grid, s {:.4}..{:.4} m at {:.6} m, z {:.4}..{:.4} m at {:.6} m{}",
                g.s.len(),
                g.z.len(),
                s0,
                s1,
                self.spacing_m(),
                g.z.first(),
                g.z.last(),
                g.z.mean_step(),
                if matches!(g.z, Axis::Nodes(_)) { " (non-uniform z)" } else { "" }
            ),
            Geometry::Mesh(m) => {
                let (z0, z1) = m.z_range_m();
                let (h0, h1) = m.h_range_m();
                format!(
                    "3D triangle mesh: {} vertices, {} triangles, s {:.4}..{:.4} m, z {:.4}..{:.4} m, heights {:.4}..{:.4} m",
                    m.vertices_m.len(),
                    m.triangles.len(),
                    s0,
                    s1,
                    z0,
                    z1,
                    h0,
                    h1
                )
            }
        }
    }

    /// The height a contact point sees over its footprint, the rectangle
    /// `[s − half_length, s + half_length] × [z − half_width, z + half_width]` (m).
    ///
    /// * `Point`: `height_m(s, z)`.
    /// * `Average`: the mean height over the rectangle, $\frac{1}{A}\iint h\,\mathrm{d}s\,\mathrm{d}z$.
    /// * `Envelope`: the maximum height over the rectangle (a rigid tread element of that size
    ///   rests on the highest point under it).
    ///
    /// Both integrals are exact, not sampled: the road is linear (bilinear) between samples, so
    /// the trapezoid rule on the breakpoints {edges, every sample inside} integrates it exactly
    /// and its maximum lies on one of those breakpoints. The cost is proportional to the number
    /// of road samples under the footprint. The footprint is clamped to the sampled range (the
    /// end value is held beyond it). With this, texture finer than the tyre's contact-point
    /// spacing is averaged (or enveloped) instead of aliased; use half the spacing of the
    /// contact points as the half sizes. A profile ignores the lateral extent.
    pub fn footprint_height_m(&self, s_m: f64, z_m: f64, half_length_m: f64, half_width_m: f64, mode: FootprintMode) -> f64 {
        let hl = half_length_m.abs();
        let hw = half_width_m.abs();
        if let Geometry::Mesh(m) = self {
            return mesh_footprint(m, s_m, z_m, hl, hw, mode);
        }
        match mode {
            FootprintMode::Point => self.height_m(s_m, z_m),
            FootprintMode::Average => {
                let mut sum = 0.0;
                let mut wsum = 0.0;
                match self {
                    Geometry::Profile(p) => return p.mean_m(s_m - hl, s_m + hl),
                    Geometry::Mesh(_) => unreachable!("handled above"),
                    Geometry::Surface(g) => g.s.for_each_break(s_m - hl, s_m + hl, |s, ws| {
                        g.z.for_each_break(z_m - hw, z_m + hw, |z, wz| {
                            sum += ws * wz * g.height_m(s, z);
                            wsum += ws * wz;
                        })
                    }),
                }
                sum / wsum
            }
            FootprintMode::Envelope => {
                let mut m = f64::NEG_INFINITY;
                match self {
                    Geometry::Profile(p) => p.s.for_each_break(s_m - hl, s_m + hl, |s, _| m = m.max(p.height_m(s))),
                    Geometry::Mesh(_) => unreachable!("handled above"),
                    Geometry::Surface(g) => g.s.for_each_break(s_m - hl, s_m + hl, |s, _| {
                        g.z.for_each_break(z_m - hw, z_m + hw, |z, _| m = m.max(g.height_m(s, z)))
                    }),
                }
                m
            }
        }
    }

    /// Heights along the centre line at the s samples (for analysis: PSD, IRI, plots).
    /// For a surface the column nearest z = 0 is used; for a mesh, the heights at z = 0 at
    /// its vertices' distinct s (exact for a mesh that is a profile extruded across).
    pub fn centre_line(&self) -> (Vec<f64>, Vec<f64>) {
        match self {
            Geometry::Profile(p) => ((0..p.s.len()).map(|i| p.s.node(i)).collect(), p.height_m.clone()),
            Geometry::Surface(g) => {
                let nz = g.z.len();
                let j = (0..nz)
                    .min_by(|&a, &b| g.z.node(a).abs().partial_cmp(&g.z.node(b).abs()).unwrap())
                    .unwrap_or(0);
                let s: Vec<f64> = (0..g.s.len()).map(|i| g.s.node(i)).collect();
                let h = (0..g.s.len()).map(|i| g.height_m[i * nz + j]).collect();
                (s, h)
            }
            Geometry::Mesh(m) => {
                let mut s: Vec<f64> = m.vertices_m.iter().map(|v| v[0]).collect();
                s.sort_by(|a, b| a.partial_cmp(b).unwrap());
                s.dedup();
                let h = s.iter().map(|&x| m.height_m(x, 0.0)).collect();
                (s, h)
            }
        }
    }
}

/// A road: what the contact stage asks for heights. `s` starts at 0 at the first sample;
/// `station_offset_m` is the file's own coordinate of that sample (e.g. an OpenCRG
/// `u_start`, or the first station of a measured profile), kept for reports.
#[derive(Debug, Clone)]
pub struct Road {
    pub geometry: Geometry,
    pub station_offset_m: f64,
    /// What the reader noticed and did (NaN holes filled, channels ignored, …).
    pub notes: Vec<String>,
}

impl Road {
    pub fn new(geometry: Geometry) -> Road {
        Road { geometry, station_offset_m: 0.0, notes: Vec::new() }
    }

    /// Height (m, +y up) at road coordinate `s_m` (m from the start) and lateral offset `z_m`
    /// (m, + to the right of the centre line). Allocation-free; outside the sampled range the
    /// end value is held (unless a file's border mode says otherwise).
    #[inline]
    pub fn height_m(&self, s_m: f64, z_m: f64) -> f64 {
        self.geometry.height_m(s_m, z_m)
    }

    /// `[∂h/∂s, ∂h/∂z]` (m/m) of the interpolant; 0 along an axis outside its range.
    #[inline]
    pub fn slope(&self, s_m: f64, z_m: f64) -> [f64; 2] {
        self.geometry.slope(s_m, z_m)
    }

    /// Unit normal `(−∂h/∂s, 1, −∂h/∂z)/‖·‖` in model-frame (x, y, z) components.
    #[inline]
    pub fn normal(&self, s_m: f64, z_m: f64) -> [f64; 3] {
        self.geometry.normal(s_m, z_m)
    }

    /// See [`Geometry::footprint_height_m`]. The footprint mean over a profile (the default
    /// road, queried at every contact point at every step) is inlined into the caller: the
    /// same operations as through the general query, without its call.
    #[inline]
    pub fn footprint_height_m(&self, s_m: f64, z_m: f64, half_length_m: f64, half_width_m: f64, mode: FootprintMode) -> f64 {
        if let (Geometry::Profile(p), FootprintMode::Average) = (&self.geometry, mode) {
            let hl = half_length_m.abs();
            return p.mean_m(s_m - hl, s_m + hl);
        }
        self.geometry.footprint_height_m(s_m, z_m, half_length_m, half_width_m, mode)
    }

    pub fn s_range_m(&self) -> (f64, f64) {
        self.geometry.s_range_m()
    }

    pub fn z_range_m(&self) -> Option<(f64, f64)> {
        self.geometry.z_range_m()
    }

    pub fn spacing_m(&self) -> f64 {
        self.geometry.spacing_m()
    }

    pub fn lateral_spacing_m(&self) -> Option<f64> {
        self.geometry.lateral_spacing_m()
    }

    pub fn is_3d(&self) -> bool {
        matches!(self.geometry, Geometry::Surface(_) | Geometry::Mesh(_))
    }

    pub fn describe(&self) -> String {
        let mut d = self.geometry.describe();
        if self.station_offset_m != 0.0 {
            d.push_str(&format!("; s = 0 is the file's station {} m", self.station_offset_m));
        }
        d
    }

    pub fn centre_line(&self) -> (Vec<f64>, Vec<f64>) {
        self.geometry.centre_line()
    }
}

/// Footprint sampling of a mesh: the point query for `Point`; for `Average` the mean and for
/// `Envelope` the maximum over a 5 × 5 grid on the footprint rectangle (5 × 1 without width).
/// Sampled, not exact as for grids: a mesh has no breakpoint lattice to integrate on.
fn mesh_footprint(m: &MeshRoad, s_m: f64, z_m: f64, hl: f64, hw: f64, mode: FootprintMode) -> f64 {
    if mode == FootprintMode::Point || (hl == 0.0 && hw == 0.0) {
        return m.height_m(s_m, z_m);
    }
    const N: usize = 5;
    let nz = if hw > 0.0 { N } else { 1 };
    let (mut sum, mut max) = (0.0, f64::NEG_INFINITY);
    for i in 0..N {
        let s = s_m - hl + 2.0 * hl * i as f64 / (N - 1) as f64;
        for j in 0..nz {
            let z = if nz == 1 { z_m } else { z_m - hw + 2.0 * hw * j as f64 / (N - 1) as f64 };
            let h = m.height_m(s, z);
            sum += h;
            max = max.max(h);
        }
    }
    match mode {
        FootprintMode::Envelope => max,
        _ => sum / (N * nz) as f64,
    }
}
