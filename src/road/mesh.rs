//! Triangle-mesh roads: a surface of triangles in road coordinates, for shapes a height grid
//! cannot hold (the near-vertical flank of a half-round obstacle, curbs, cleats).
//!
//! Vertices are kept in f64 road coordinates `(s, h, z)` (m): `s` along the road from the
//! mesh's smallest x (the file's x of that vertex is [`super::Road::station_offset_m`]), `h`
//! up, `z` to the right. The search is parry3d's: its [`TriMesh`] (a BVH, f32) finds the
//! triangle hit by a vertical ray from above (the top surface, what a tyre rolling on the road
//! touches) or, for [`MeshRoad::closest_point`], the triangle nearest to a point. The value is
//! then ours, in f64 from that triangle's own vertices:
//! $$ h(s,z) = h_0 - \frac{n_s (s - s_0) + n_z (z - z_0)}{n_h}, \qquad
//!    \mathbf n = \frac{(\mathbf p_1-\mathbf p_0)\times(\mathbf p_2-\mathbf p_0)}{\lVert\cdot\rVert},\ n_h > 0, $$
//! with the normal in model-frame components `(x, y, z) = (s, h, z)`, as
//! [`super::Geometry::normal`] gives for grids. So a mesh made of a grid's triangles returns
//! the grid's heights and normals to rounding (a test checks it). parry's f32 coordinates are
//! taken relative to the mesh's centre, so they resolve a road of length L to about L·6e-8.
//!
//! Outside the mesh's footprint (beyond its ends, or over a hole) the ray misses; the height
//! is then that of the mesh point nearest to the query (the border value is held, as grids
//! do). The contact stage checks the s and z ranges before a run.

use parry3d::math::Vector;
use parry3d::query::{PointQueryWithLocation, Ray, RayCast};
use parry3d::shape::TriMesh;

/// A triangle-mesh road surface (see the module docs).
#[derive(Clone)]
pub struct MeshRoad {
    /// Vertices `[s, h, z]` in m.
    pub vertices_m: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
    /// Unit normals per triangle, `[n_s, n_h, n_z]`, oriented up (`n_h ≥ 0`).
    normals: Vec<[f64; 3]>,
    mesh: TriMesh,
    /// Centre subtracted before handing coordinates to parry (f32).
    centre: [f64; 3],
    lo: [f64; 3],
    hi: [f64; 3],
}

impl std::fmt::Debug for MeshRoad {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshRoad")
            .field("vertices", &self.vertices_m.len())
            .field("triangles", &self.triangles.len())
            .field("lo", &self.lo)
            .field("hi", &self.hi)
            .finish()
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl MeshRoad {
    /// Build from vertices `[s, h, z]` (m) and triangles (0-based vertex indices). Errors say
    /// which triangle is bad (index out of range, repeated vertex, zero area).
    pub fn new(vertices_m: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<MeshRoad, String> {
        if triangles.is_empty() {
            return Err("a mesh road needs at least one triangle".into());
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in &vertices_m {
            for k in 0..3 {
                if !(v[k].abs() < 1e7) {
                    return Err(format!("vertex {v:?} m is not finite or beyond 1e7 m"));
                }
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max).max(1e-300);
        let mut normals = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= vertices_m.len()) {
                return Err(format!("triangle {}: vertex {} does not exist ({} vertices)", t + 1, i + 1, vertices_m.len()));
            }
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return Err(format!("triangle {}: a vertex appears twice ({} {} {})", t + 1, tri[0] + 1, tri[1] + 1, tri[2] + 1));
            }
            let p = tri.map(|i| vertices_m[i as usize]);
            let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if !(len > 1e-14 * size * size) {
                return Err(format!("triangle {}: zero area (vertices {} {} {})", t + 1, tri[0] + 1, tri[1] + 1, tri[2] + 1));
            }
            let sign = if n[1] < 0.0 { -1.0 } else { 1.0 };
            normals.push([sign * n[0] / len, sign * n[1] / len, sign * n[2] / len]);
        }
        let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
        let local: Vec<Vector> = vertices_m
            .iter()
            .map(|v| Vector::new((v[0] - centre[0]) as f32, (v[1] - centre[1]) as f32, (v[2] - centre[2]) as f32))
            .collect();
        let mesh = TriMesh::new(local, triangles.clone()).map_err(|e| format!("parry3d TriMesh: {e}"))?;
        Ok(MeshRoad { vertices_m, triangles, normals, mesh, centre, lo, hi })
    }

    /// The sampled s range (m).
    pub fn s_range_m(&self) -> (f64, f64) {
        (self.lo[0], self.hi[0])
    }

    /// The sampled lateral range (m).
    pub fn z_range_m(&self) -> (f64, f64) {
        (self.lo[2], self.hi[2])
    }

    /// The height range of the vertices (m).
    pub fn h_range_m(&self) -> (f64, f64) {
        (self.lo[1], self.hi[1])
    }

    /// The triangle under `(s, z)` (the top one), by a downward ray through the BVH.
    #[inline]
    fn triangle_under(&self, s_m: f64, z_m: f64) -> Option<usize> {
        let top = (self.hi[1] - self.centre[1]) + 1.0;
        let origin = Vector::new((s_m - self.centre[0]) as f32, top as f32, (z_m - self.centre[2]) as f32);
        let ray = Ray::new(origin, Vector::new(0.0, -1.0, 0.0));
        let reach = (self.hi[1] - self.lo[1]) + 2.0;
        self.mesh.cast_local_ray_and_get_normal(&ray, reach as f32, false).map(|hit| hit.subshape as usize)
    }

    /// The triangle nearest to the point `p = [s, h, z]` (m).
    #[inline]
    fn triangle_nearest(&self, p: [f64; 3]) -> usize {
        let q = Vector::new((p[0] - self.centre[0]) as f32, (p[1] - self.centre[1]) as f32, (p[2] - self.centre[2]) as f32);
        let (_, (tri, _)) = self.mesh.project_local_point_and_get_location(q, false);
        tri as usize
    }

    /// Height of triangle `t`'s plane at `(s, z)`; `None` for a vertical triangle.
    #[inline]
    fn plane_height(&self, t: usize, s_m: f64, z_m: f64) -> Option<f64> {
        let n = self.normals[t];
        if n[1] < 1e-9 {
            return None;
        }
        let p0 = self.vertices_m[self.triangles[t][0] as usize];
        Some(p0[1] - (n[0] * (s_m - p0[0]) + n[2] * (z_m - p0[2])) / n[1])
    }

    /// Height (m) of the top surface at `(s, z)` and the triangle it lies on.
    #[inline]
    pub fn height_and_triangle(&self, s_m: f64, z_m: f64) -> (f64, usize) {
        if let Some(t) = self.triangle_under(s_m, z_m) {
            if let Some(h) = self.plane_height(t, s_m, z_m) {
                return (h, t);
            }
        }
        // Missed (outside the footprint) or hit a vertical face edge-on: the nearest point.
        let mid = 0.5 * (self.lo[1] + self.hi[1]);
        let (p, _, t) = self.closest_point([s_m, mid, z_m]);
        (p[1], t)
    }

    /// Height (m) of the top surface at `(s, z)`.
    #[inline]
    pub fn height_m(&self, s_m: f64, z_m: f64) -> f64 {
        self.height_and_triangle(s_m, z_m).0
    }

    /// Unit upward normal `(n_x, n_y, n_z)` (model frame) of the top surface at `(s, z)`.
    #[inline]
    pub fn normal(&self, s_m: f64, z_m: f64) -> [f64; 3] {
        self.normals[self.height_and_triangle(s_m, z_m).1]
    }

    /// `[∂h/∂s, ∂h/∂z]` of the top surface; a vertical face gives ±1e12 (a wall).
    #[inline]
    pub fn slope(&self, s_m: f64, z_m: f64) -> [f64; 2] {
        let n = self.normal(s_m, z_m);
        let ny = n[1].max(1e-12);
        [-n[0] / ny, -n[2] / ny]
    }

    /// The point of the mesh nearest to `p = [s, h, z]` (m), the unit normal of its triangle
    /// (oriented up) and the triangle's index. The point is projected in f64 onto the
    /// triangle parry's BVH found (f32), so it lies on that triangle to rounding.
    pub fn closest_point(&self, p: [f64; 3]) -> ([f64; 3], [f64; 3], usize) {
        let t = self.triangle_nearest(p);
        let v = self.triangles[t].map(|i| self.vertices_m[i as usize]);
        (closest_on_triangle(p, v), self.normals[t], t)
    }

    /// Mean number of vertices per metre along s, as a spacing (m) for footprint sampling.
    pub fn spacing_m(&self) -> f64 {
        let (a, b) = self.s_range_m();
        (b - a) / (self.vertices_m.len().max(2) - 1) as f64
    }
}

/// Closest point of triangle `v` to `p` (Ericson, *Real-Time Collision Detection*, §5.1.5:
/// Voronoi regions of the vertices, edges and face).
pub fn closest_on_triangle(p: [f64; 3], v: [[f64; 3]; 3]) -> [f64; 3] {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let add = |a: [f64; 3], b: [f64; 3], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]];
    let (a, b, c) = (v[0], v[1], v[2]);
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return add(a, ab, d1 / (d1 - d3));
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return add(a, ac, d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return add(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    let (w1, w2) = (vb * denom, vc * denom);
    [a[0] + ab[0] * w1 + ac[0] * w2, a[1] + ab[1] * w1 + ac[1] * w2, a[2] + ab[2] * w1 + ac[2] * w2]
}
