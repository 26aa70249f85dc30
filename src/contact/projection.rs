//! The contact points' compliances along their road frames (DESIGN.md §7a): with the
//! Cartesian instantaneous compliance H₀ (blocks `[F_y; F_x; F_z]`, Nc each) and each point's
//! normal `n_i` and tangents `t_ic` ([`Frame`]),
//!
//! ```text
//! N_ij = n_iᵀ H₀[i, j] n_j,   T_(c,i),(e,j) = t_icᵀ H₀[i, j] t_je,
//! NT_i,(e,j) = n_iᵀ H₀[i, j] t_je,   TN_(c,i),j = t_icᵀ H₀[i, j] n_j .
//! ```
//!
//! On a rough road every loaded point's normal turns at every step, so these are rebuilt at
//! every step over the points that can touch. [`Compliances::rebuild`] does it in two passes,
//! `W = H₀ P` over the columns of those points (each column a combination of the point's
//! Cartesian columns, contiguous over the rows that can touch) and then `Pᵀ W` row by row, `P`
//! the block-diagonal matrix of the frames; `Compliances::rebuild_pairwise` (tests), each 3 × 3
//! block's quadratic forms pair by pair, is its oracle.

use super::normal::{Frame, BLOCK};
use faer::Mat;
use std::ops::Range;

/// `N`, `T`, `NT` and `TN` of the points that can touch, and the first pass's scratch.
pub struct Compliances {
    /// `N` (Nc × Nc).
    pub n: Mat<f64>,
    /// `T` ((nt·Nc)², row-major: `(c·Nc + i)·nt·Nc + e·Nc + j`).
    pub t: Vec<f64>,
    /// `NT` (Nc × nt·Nc) by columns: `(e·Nc + j)·Nc + i`; the normal displacement of the
    /// tangential forces.
    pub nt: Vec<f64>,
    /// `TN` (nt·Nc × Nc) by columns: `j·nt·Nc + c·Nc + i`; the tangential displacement of the
    /// normal forces.
    pub tn: Vec<f64>,
    nc: usize,
    /// Tangents per point (1 or 2) and Cartesian force blocks (2 or 3).
    ntan: usize,
    dirs: usize,
    /// `H₀ P` for one point's frame directions (normal, then the tangents), dirs·Nc rows each.
    w: Vec<f64>,
    /// The points' frame directions by component, `dir[(d·3 + a)·Nc + i]` (d = 0 the normal,
    /// 1.. the tangents; a = x, y, z), and a column of T before it is strided into place.
    dir: Vec<f64>,
    tmp: Vec<f64>,
}

impl Compliances {
    pub fn new(nc: usize, ntan: usize, dirs: usize) -> Compliances {
        Compliances {
            n: Mat::zeros(nc, nc),
            t: vec![0.0; ntan * nc * ntan * nc],
            nt: vec![0.0; ntan * nc * nc],
            tn: vec![0.0; ntan * nc * nc],
            nc,
            ntan,
            dirs,
            w: vec![0.0; (1 + ntan) * dirs * nc],
            dir: vec![0.0; 3 * (1 + ntan) * nc],
            tmp: vec![0.0; nc],
        }
    }

    /// The Cartesian axes (x, y, z of e1) the force blocks hold.
    fn axes(&self) -> &'static [usize] {
        if self.dirs == 3 {
            &[0, 1, 2]
        } else {
            &[0, 1]
        }
    }

    /// Store the projection of frame direction `c` of point i against direction `d` of point
    /// j (0 the normal, 1.. the tangents).
    #[cfg(test)]
    fn put(&mut self, i: usize, c: usize, j: usize, d: usize, v: f64) {
        let (nc, nt) = (self.nc, self.ntan);
        match (c, d) {
            (0, 0) => self.n[(i, j)] = v,
            (0, e) => self.nt[((e - 1) * nc + j) * nc + i] = v,
            (c, 0) => self.tn[j * nt * nc + (c - 1) * nc + i] = v,
            (c, e) => self.t[((c - 1) * nc + i) * nt * nc + (e - 1) * nc + j] = v,
        }
    }

    /// Rebuild the entries of the columns of the points `cand` (those that can touch,
    /// ascending) in the rows of the points `near` (a range that holds them; a row between
    /// candidates is rebuilt too, from its point's frame as it was), from `h0` and the frames;
    /// the other entries are left as they were.
    pub fn rebuild(&mut self, h0: &Mat<f64>, frames: &[Frame], cand: &[usize], near: Range<usize>) {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::has_avx2() {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.rebuild_avx2(h0, frames, cand, near) };
        }
        self.rebuild_body(h0, frames, cand, near)
    }

    /// [`Compliances::rebuild`] compiled for AVX2: the same operations in the same order (no
    /// fused multiply-add), so the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn rebuild_avx2(&mut self, h0: &Mat<f64>, frames: &[Frame], cand: &[usize], near: Range<usize>) {
        self.rebuild_body(h0, frames, cand, near)
    }

    #[inline(always)]
    fn rebuild_body(&mut self, h0: &Mat<f64>, frames: &[Frame], cand: &[usize], near: Range<usize>) {
        if self.dirs == 2 && self.ntan == 1 {
            return self.rebuild_plane(h0, frames, cand, near);
        }
        self.rebuild_general(h0, frames, cand, near)
    }

    /// Any blocks and tangents: `W = H₀ P` for point j's frame directions, then `Pᵀ W`.
    #[inline(always)]
    fn rebuild_general(&mut self, h0: &Mat<f64>, frames: &[Frame], cand: &[usize], near: Range<usize>) {
        let (nc, nt, dirs) = (self.nc, self.ntan, self.dirs);
        let axes = self.axes();
        let nd = 1 + nt;
        let rows = dirs * nc;
        let lateral = dirs == 3;
        let Compliances { n, t, nt: ntm, tn, w, dir, tmp, .. } = self;
        // The frames' directions by component (d·3 + a), over the rows in `near`.
        for i in near.clone() {
            for d in 0..nd {
                let v = direction(&frames[i], d);
                for a in 0..3 {
                    dir[(d * 3 + a) * nc + i] = v[a];
                }
            }
        }
        let m = near.len();
        for &j in cand {
            // W_d = Σ_a H₀[:, (a, j)] P_j[a][d] over the rows in `near`.
            for d in 0..nd {
                let wd = &mut w[d * rows..(d + 1) * rows];
                for b in 0..dirs {
                    wd[b * nc + near.start..b * nc + near.end].iter_mut().for_each(|v| *v = 0.0);
                }
                for &a in axes {
                    let s = dir[(d * 3 + a) * nc + j];
                    if s == 0.0 {
                        continue;
                    }
                    let col = h0.col_as_slice(BLOCK[a] * nc + j);
                    for b in 0..dirs {
                        let r = b * nc + near.start..b * nc + near.end;
                        let (o, h) = (&mut wd[r.clone()], &col[r]);
                        for k in 0..m {
                            o[k] += h[k] * s;
                        }
                    }
                }
            }
            // Pᵀ W: the rows' direction c against W_d (the blocks are y, x, z).
            for d in 0..nd {
                let wd = &w[d * rows..(d + 1) * rows];
                let at = |b: usize| &wd[b * nc + near.start..b * nc + near.end];
                let (wy, wx) = (at(0), at(1));
                let wz = if lateral { at(2) } else { wy };
                for c in 0..nd {
                    let comp = |a: usize| &dir[(c * 3 + a) * nc + near.start..(c * 3 + a) * nc + near.end];
                    let (dx, dy, dz) = (comp(0), comp(1), comp(2));
                    let out: &mut [f64] = match (c, d) {
                        (0, 0) => &mut n.col_as_slice_mut(j)[near.clone()],
                        (0, e) => &mut ntm[((e - 1) * nc + j) * nc + near.start..((e - 1) * nc + j) * nc + near.end],
                        (c, 0) => &mut tn[j * nt * nc + (c - 1) * nc + near.start..j * nt * nc + (c - 1) * nc + near.end],
                        _ => &mut tmp[..m],
                    };
                    let (out, dx, dy, dz, wx, wy, wz) = (&mut out[..m], &dx[..m], &dy[..m], &dz[..m], &wx[..m], &wy[..m], &wz[..m]);
                    if lateral {
                        for k in 0..m {
                            out[k] = dx[k] * wx[k] + dy[k] * wy[k] + dz[k] * wz[k];
                        }
                    } else {
                        for k in 0..m {
                            out[k] = dx[k] * wx[k] + dy[k] * wy[k];
                        }
                    }
                    if c > 0 && d > 0 {
                        // T is row-major: the column (d, j) strides by a row.
                        for (k, i) in near.clone().enumerate() {
                            t[((c - 1) * nc + i) * nt * nc + (d - 1) * nc + j] = tmp[k];
                        }
                    }
                }
            }
        }
    }

    /// The plane case (blocks y, x; one tangent) in one pass per column: both passes of
    /// [`Compliances::rebuild_general`] fused over the rows, the four Cartesian
    /// column segments of point j read once for the four products. The operations are the
    /// general loop's, in its order (`W` summed from 0 over x then y; a zero component adds
    /// `0.0 + h·0 = 0.0`, as skipping it leaves 0), so the same bits for a finite H₀.
    #[inline(always)]
    fn rebuild_plane(&mut self, h0: &Mat<f64>, frames: &[Frame], cand: &[usize], near: Range<usize>) {
        let nc = self.nc;
        let Compliances { n, t, nt: ntm, tn, dir, tmp, .. } = self;
        for i in near.clone() {
            let f = &frames[i];
            dir[i] = f.n[0];
            dir[nc + i] = f.n[1];
            dir[3 * nc + i] = f.t[0][0];
            dir[4 * nc + i] = f.t[0][1];
        }
        let (lo, hi) = (near.start, near.end);
        let m = hi - lo;
        let (nx, ny, tx, ty) = (&dir[lo..hi], &dir[nc + lo..nc + hi], &dir[3 * nc + lo..3 * nc + hi], &dir[4 * nc + lo..4 * nc + hi]);
        for &j in cand {
            // Point j's normal and tangent (x, y): the columns' weights.
            let (snx, sny, stx, sty) = (dir[j], dir[nc + j], dir[3 * nc + j], dir[4 * nc + j]);
            // Column x of point j (block 1) and column y (block 0), each over the y rows then the x rows.
            let (cx, cy) = (h0.col_as_slice(nc + j), h0.col_as_slice(j));
            let (xy, xx, yy, yx) = (&cx[lo..hi], &cx[nc + lo..nc + hi], &cy[lo..hi], &cy[nc + lo..nc + hi]);
            let on = &mut n.col_as_slice_mut(j)[lo..hi];
            let (ont, otn) = (&mut ntm[j * nc + lo..j * nc + hi], &mut tn[j * nc + lo..j * nc + hi]);
            let ott = &mut tmp[..m];
            for k in 0..m {
                // W for the normal of j and for its tangent, rows y and x.
                let wny = 0.0 + xy[k] * snx + yy[k] * sny;
                let wnx = 0.0 + xx[k] * snx + yx[k] * sny;
                let wty = 0.0 + xy[k] * stx + yy[k] * sty;
                let wtx = 0.0 + xx[k] * stx + yx[k] * sty;
                on[k] = nx[k] * wnx + ny[k] * wny;
                ont[k] = nx[k] * wtx + ny[k] * wty;
                otn[k] = tx[k] * wnx + ty[k] * wny;
                ott[k] = tx[k] * wtx + ty[k] * wty;
            }
            // T is row-major: the column j strides by a row.
            for (k, i) in near.clone().enumerate() {
                t[i * nc + j] = ott[k];
            }
        }
    }

    /// [`Compliances::rebuild`] pair by pair: each 3 × 3 block `H₀[i, j]` gathered and its
    /// quadratic forms summed (the oracle).
    #[cfg(test)]
    pub fn rebuild_pairwise(&mut self, h0: &Mat<f64>, frames: &[Frame], cand: &[usize], near: Range<usize>) {
        let nc = self.nc;
        let axes = self.axes();
        let nd = 1 + self.ntan;
        for &j in cand {
            for i in near.clone() {
                let mut b = [[0.0; 3]; 3];
                for &a in axes {
                    for &c in axes {
                        b[a][c] = h0[(BLOCK[a] * nc + i, BLOCK[c] * nc + j)];
                    }
                }
                for c in 0..nd {
                    for d in 0..nd {
                        let (x, y) = (direction(&frames[i], c), direction(&frames[j], d));
                        let mut v = 0.0;
                        for &a in axes {
                            for &e in axes {
                                v += x[a] * b[a][e] * y[e];
                            }
                        }
                        self.put(i, c, j, d, v);
                    }
                }
            }
        }
    }
}

/// A frame's direction `d`: 0 the normal, 1 and 2 the tangents.
#[inline]
fn direction(f: &Frame, d: usize) -> &[f64; 3] {
    if d == 0 {
        &f.n
    } else {
        &f.t[d - 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_two_pass_projection_equals_the_pairwise_quadratic_forms() {
        // An unsymmetric H₀ (a rotating tyre's is), tilted frames on every point, and a
        // candidate set with gaps inside its range: the entries of the candidates' columns in
        // the range's rows must agree to round-off, and the others must be left alone.
        let nc = 7;
        for (dirs, ntan) in [(2usize, 1usize), (3, 2)] {
            let h0 = Mat::from_fn(dirs * nc, dirs * nc, |r, c| ((r * 7 + c * 13) % 17) as f64 * 1.3e-7 - 9.1e-7 + (r as f64 * 0.7 + c as f64).sin() * 1e-8);
            let frames: Vec<Frame> = (0..nc).map(|i| Frame::from_slopes(0.3 * (i as f64).sin(), 0.2 * (1.3 * i as f64).cos(), dirs == 3)).collect();
            let cand = [1usize, 2, 4, 5];
            let mut fast = Compliances::new(nc, ntan, dirs);
            let mut slow = Compliances::new(nc, ntan, dirs);
            for c in [&mut fast, &mut slow] {
                c.n.fill(7.0);
                c.t.fill(7.0);
                c.nt.fill(7.0);
                c.tn.fill(7.0);
            }
            fast.rebuild(&h0, &frames, &cand, 1..6);
            slow.rebuild_pairwise(&h0, &frames, &cand, 1..6);
            if dirs == 2 {
                // The plane kernel does the general loop's operations in its order: the same bits.
                let mut general = Compliances::new(nc, ntan, dirs);
                general.n.fill(7.0);
                general.t.fill(7.0);
                general.nt.fill(7.0);
                general.tn.fill(7.0);
                general.rebuild_general(&h0, &frames, &cand, 1..6);
                let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
                let (fnm, gnm): (Vec<f64>, Vec<f64>) = ((0..nc * nc).map(|k| fast.n[(k % nc, k / nc)]).collect(), (0..nc * nc).map(|k| general.n[(k % nc, k / nc)]).collect());
                for (name, a, b) in [("N", &fnm[..], &gnm[..]), ("T", &fast.t[..], &general.t[..]), ("NT", &fast.nt[..], &general.nt[..]), ("TN", &fast.tn[..], &general.tn[..])] {
                    assert!(same(a, b), "{name}: the plane kernel differs from the general loop: got {a:?}, expected {b:?}");
                }
            }
            let scale = 1e-6;
            let mut compared = 0;
            for i in 0..nc {
                for j in 0..nc {
                    let inside = (1..6).contains(&i) && cand.contains(&j);
                    for c in 0..=ntan {
                        for d in 0..=ntan {
                            let get = |m: &Compliances| match (c, d) {
                                (0, 0) => m.n[(i, j)],
                                (0, e) => m.nt[((e - 1) * nc + j) * nc + i],
                                (c, 0) => m.tn[j * ntan * nc + (c - 1) * nc + i],
                                (c, e) => m.t[((c - 1) * nc + i) * ntan * nc + (e - 1) * nc + j],
                            };
                            let (got, expected) = (get(&fast), get(&slow));
                            if inside {
                                assert!((got - expected).abs() <= 1e-14 * scale, "dirs {dirs}: ({i}, {c}) against ({j}, {d}): got {got:e}, expected {expected:e}");
                                assert!(got != 7.0, "dirs {dirs}: ({i}, {c}) against ({j}, {d}) was not rebuilt");
                                compared += 1;
                            } else {
                                assert_eq!((got, expected), (7.0, 7.0), "dirs {dirs}: ({i}, {c}) against ({j}, {d}) is outside the rows and columns rebuilt");
                            }
                        }
                    }
                }
            }
            assert_eq!(compared, 5 * 4 * (1 + ntan) * (1 + ntan));
        }
    }
}
