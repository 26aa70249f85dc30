//! An upper bound on the road's height over a rectangle of `(s, z)`: what the contact step
//! uses to know, without querying the road at every step, that a contact point is far clear
//! of it ([`crate::contact`]'s reach).
//!
//! The road is piecewise linear (bilinear on a grid) between its nodes, so over any rectangle
//! its height, its footprint mean and its footprint envelope are all at most the highest node
//! of the cells the rectangle touches (the nodes bracketing each end included: held ends are
//! those nodes too).

use super::surface::{Border, Geometry, Profile, Surface};
use super::Axis;

/// The nodes of the cells that `[a, b]` touches, with `a` and `b` clamped to the axis (a held
/// end is its end node): first and last node index.
fn node_span(axis: &Axis, a: f64, b: f64) -> (usize, usize) {
    let (ia, _) = axis.locate(a.min(b));
    let (ib, _) = axis.locate(a.max(b));
    (ia, ib + 1)
}

/// Whether `[a, b]` reaches outside the axis' sampled range.
fn leaves(axis: &Axis, a: f64, b: f64) -> bool {
    a < axis.first() || b > axis.last()
}

impl Profile {
    fn ceiling_m(&self, s_lo: f64, s_hi: f64) -> f64 {
        let (i0, i1) = node_span(&self.s, s_lo, s_hi);
        self.height_m[i0..=i1].iter().fold(f64::NEG_INFINITY, |m, &h| m.max(h))
    }
}

impl Surface {
    fn ceiling_m(&self, s_lo: f64, s_hi: f64, z_lo: f64, z_hi: f64) -> Option<f64> {
        // What a border adds beyond the range: a held end its offset, a "zero" border its
        // constant; a periodic one may bring any node, and is not bounded here.
        let mut offset = 0.0;
        let mut constant = f64::NEG_INFINITY;
        for (axis, border, a, b) in [(&self.s, self.border_s, s_lo, s_hi), (&self.z, self.border_z, z_lo, z_hi)] {
            if !leaves(axis, a, b) {
                continue;
            }
            match border {
                Border::Keep { offset_m } => offset += offset_m.max(0.0),
                Border::Zero { offset_m } => constant = constant.max(offset_m),
                Border::Repeat => return None,
            }
        }
        let (i0, i1) = node_span(&self.s, s_lo, s_hi);
        let (j0, j1) = node_span(&self.z, z_lo, z_hi);
        let nz = self.z.len();
        let mut m = f64::NEG_INFINITY;
        for i in i0..=i1 {
            for &h in &self.height_m[i * nz + j0..=i * nz + j1] {
                m = m.max(h);
            }
        }
        Some((m + offset).max(constant))
    }
}

impl Geometry {
    /// An upper bound on the height, the footprint mean and the footprint envelope anywhere in
    /// `[s_lo, s_hi] × [z_lo, z_hi]` (a profile ignores z), m: the highest node of the cells
    /// the rectangle touches, plus what a border adds beyond the range. `None` where no cheap
    /// bound exists (a periodic border, a mesh).
    pub fn height_ceiling_m(&self, s_lo: f64, s_hi: f64, z_lo: f64, z_hi: f64) -> Option<f64> {
        match self {
            Geometry::Profile(p) => Some(p.ceiling_m(s_lo, s_hi)),
            Geometry::Surface(g) => g.ceiling_m(s_lo, s_hi, z_lo, z_hi),
            Geometry::Mesh(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{FootprintMode, Road};
    use super::*;

    /// The largest of many queries over the rectangle: footprint envelopes (exact maxima of the
    /// interpolant over their footprints) on a fine lattice, which the ceiling must bound and,
    /// where the rectangle holds a node, meet.
    fn sampled_max(road: &Road, s: (f64, f64), z: (f64, f64)) -> f64 {
        let mut m = f64::NEG_INFINITY;
        for a in 0..=40 {
            let sa = s.0 + (s.1 - s.0) * a as f64 / 40.0;
            for b in 0..=8 {
                let zb = z.0 + (z.1 - z.0) * b as f64 / 8.0;
                for mode in [FootprintMode::Point, FootprintMode::Average, FootprintMode::Envelope] {
                    m = m.max(road.footprint_height_m(sa, zb, 0.0, 0.0, mode));
                }
            }
        }
        m
    }

    #[test]
    fn a_profile_ceiling_bounds_every_query_and_is_the_highest_node_it_covers() {
        let s = Axis::from_positions(vec![0.0, 0.01, 0.02, 0.035, 0.05, 0.06]);
        let h = vec![0.0, 2e-3, -1e-3, 4e-3, 1e-3, 3e-3];
        let road = Road::new(Geometry::Profile(Profile::new(s, h)));
        // [0.012, 0.018] lies in cell 1: its nodes 1 and 2 (2 mm, −1 mm).
        let cases = [((0.012, 0.018), 2e-3), ((0.021, 0.04), 4e-3), ((-1.0, 0.005), 2e-3), ((0.055, 9.0), 3e-3), ((0.051, 0.052), 3e-3)];
        for ((a, b), expected) in cases {
            let got = road.geometry.height_ceiling_m(a, b, 0.0, 0.0).unwrap();
            assert_eq!(got, expected, "[{a}, {b}]: got {got}, expected {expected}");
            let sampled = sampled_max(&road, (a, b), (0.0, 0.0));
            assert!(sampled <= got, "[{a}, {b}]: a query reached {sampled} above the ceiling {got}");
        }
    }

    #[test]
    fn a_surface_ceiling_bounds_its_queries_with_the_borders() {
        let (ns, nz) = (6, 4);
        let h: Vec<f64> = (0..ns * nz).map(|k| ((k * 7 % 11) as f64 - 5.0) * 1e-3).collect();
        let mk = |bs, bz| Surface {
            s: Axis::from_positions((0..ns).map(|i| i as f64 * 0.01).collect()),
            z: Axis::from_positions((0..nz).map(|j| -0.015 + j as f64 * 0.01).collect()),
            height_m: h.clone(),
            border_s: bs,
            border_z: bz,
        };
        let keep = Border::Keep { offset_m: 0.0 };
        let rects = [((0.011, 0.019), (-0.004, 0.004)), ((0.0, 0.05), (-0.015, 0.015)), ((-0.02, 0.012), (0.0, 0.03)), ((0.03, 0.08), (-0.03, -0.01))];
        for (bs, bz) in [(keep, keep), (Border::Keep { offset_m: 2e-3 }, keep), (keep, Border::Zero { offset_m: 9e-3 })] {
            let road = Road::new(Geometry::Surface(mk(bs, bz)));
            for (s, z) in rects {
                let got = road.geometry.height_ceiling_m(s.0, s.1, z.0, z.1).unwrap();
                let sampled = sampled_max(&road, s, z);
                assert!(sampled <= got, "{bs:?} {bz:?} s {s:?} z {z:?}: a query reached {sampled} above the ceiling {got}");
                // Inside the grid, the ceiling is the highest node of the touched cells.
                if s.0 >= 0.0 && s.1 <= 0.05 && z.0 >= -0.015 && z.1 <= 0.015 {
                    let (i0, i1) = ((s.0 / 0.01_f64 + 1e-9).floor() as usize, ((s.1 / 0.01_f64 - 1e-9).floor() as usize + 1).min(ns - 1));
                    let (j0, j1) = (((z.0 + 0.015) / 0.01 + 1e-9).floor() as usize, (((z.1 + 0.015) / 0.01 - 1e-9).floor() as usize + 1).min(nz - 1));
                    let expected = (i0..=i1).flat_map(|i| (j0..=j1).map(move |j| (i, j))).map(|(i, j)| h[i * nz + j]).fold(f64::NEG_INFINITY, f64::max);
                    assert_eq!(got, expected, "s {s:?} z {z:?}: got {got}, expected {expected}");
                }
            }
        }
        let periodic = Road::new(Geometry::Surface(mk(Border::Repeat, keep)));
        assert_eq!(periodic.geometry.height_ceiling_m(-0.02, 0.01, 0.0, 0.0), None, "a periodic border beyond the range has no cheap bound");
        assert!(periodic.geometry.height_ceiling_m(0.01, 0.02, 0.0, 0.0).is_some(), "inside the range a periodic border does not matter");
    }
}
