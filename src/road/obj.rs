//! Wavefront OBJ triangle-mesh roads (as Chrono ships its obstacles, e.g. `halfround_50mm.obj`).
//!
//! Read: `v x y z` vertices and `f a b c …` faces (indices 1-based, negative = relative to the
//! end, `a/t/n` forms; polygons are split into a fan of triangles); every other statement
//! (`vn`, `vt`, `o`, `g`, `s`, `usemtl`, `mtllib`, comments) is ignored.
//!
//! **Axes.** The file is taken in metres, Z up, x along the road, y to the left (the vehicle
//! convention of Chrono and ISO 8855): road coordinates `s = x − x_min`, height `h = z`,
//! lateral `z_road = −y`. The file's `x_min` becomes [`Road::station_offset_m`].

use super::mesh::MeshRoad;
use super::{Geometry, Road, RoadError};
use std::path::Path;

/// Parse an OBJ file's text into a mesh road.
pub fn read_obj(path: &Path, text: &str) -> Result<Road, RoadError> {
    let mut xyz: Vec<[f64; 3]> = Vec::new();
    let mut tris: Vec<[u32; 3]> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let body = raw.split('#').next().unwrap_or("").trim();
        let mut it = body.split_whitespace();
        match it.next() {
            Some("v") => {
                let mut c = [0.0; 3];
                for (j, name) in ["x", "y", "z"].iter().enumerate() {
                    let t = it.next().ok_or_else(|| RoadError::line(path, line, format!("vertex: missing {name}")))?;
                    c[j] = super::parse_num(path, line, &format!("vertex {name}"), t)?;
                }
                xyz.push(c);
            }
            Some("f") => {
                let mut idx: Vec<u32> = Vec::new();
                for t in it {
                    let first = t.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| RoadError::line(path, line, format!("face: '{t}' is not a vertex index")))?;
                    let n = xyz.len() as i64;
                    let abs = if i < 0 { n + i } else { i - 1 };
                    if i == 0 || abs < 0 || abs >= n {
                        return Err(RoadError::line(path, line, format!("face: vertex {i} does not exist ({n} vertices so far)")));
                    }
                    idx.push(abs as u32);
                }
                if idx.len() < 3 {
                    return Err(RoadError::line(path, line, format!("face with {} vertices (need at least 3)", idx.len())));
                }
                for j in 1..idx.len() - 1 {
                    tris.push([idx[0], idx[j], idx[j + 1]]);
                }
            }
            _ => {}
        }
    }
    if tris.is_empty() {
        return Err(RoadError::file(path, "no faces ('f' lines): not a triangle-mesh road"));
    }
    mesh_road_z_up(path, &xyz, tris, 1.0)
}

/// A mesh road from Z-up vertices `(x forward, y left, z up)` times `scale` (to metres).
pub(crate) fn mesh_road_z_up(path: &Path, xyz: &[[f64; 3]], tris: Vec<[u32; 3]>, scale: f64) -> Result<Road, RoadError> {
    let x0 = xyz.iter().map(|v| v[0]).fold(f64::INFINITY, f64::min) * scale;
    let verts: Vec<[f64; 3]> = xyz.iter().map(|v| [v[0] * scale - x0, v[2] * scale, -v[1] * scale]).collect();
    let mesh = MeshRoad::new(verts, tris).map_err(|m| RoadError::file(path, m))?;
    let mut road = Road::new(Geometry::Mesh(Box::new(mesh)));
    road.station_offset_m = x0;
    Ok(road)
}
