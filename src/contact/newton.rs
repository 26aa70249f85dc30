//! Newton on the active set for `F = p(g − H₀ F)` (one contact step).
//!
//! Residual `R(F) = F − p(g − H₀F)`, Jacobian `J = I + diag(p'(δ)) H₀`. For a monotone
//! penalty law and a positive definite H₀ the system has one solution; semi-smooth Newton
//! reaches it in a few iterations, and for γ = 1 exactly once the active set settles. For
//! γ = 1 the factorised Jacobian depends only on the active set, and the last few are kept.

use super::PenaltyLaw;
use faer::Mat;

/// How many factorised active blocks the γ = 1 solver keeps.
const CACHED_FACTORISATIONS: usize = 8;

/// Result of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonStats {
    pub iterations: usize,
    /// max |F − p(δ)| at exit, N.
    pub residual_n: f64,
    pub converged: bool,
}

/// One cached factorisation of the active block.
struct CacheSlot {
    mask: Vec<bool>,
    act: Vec<usize>,
    lu: SmallLu,
}

/// Solver with its scratch (allocation-free after construction, refactorisations included).
pub struct Newton {
    pub tol_n: f64,
    pub max_iter: usize,
    delta: Vec<f64>,
    resid: Vec<f64>,
    slope: Vec<f64>,
    mask: Vec<bool>,
    /// For γ = 1: the factorised active blocks `J_AA` of the last few active sets (mask,
    /// indices and LU), most recent first; `cached_len` of the slots hold one. Points at the
    /// edges of the patch come and go, so the active set flips between a handful of states.
    /// The slots are allocated once (n × n each), so a miss refactorises in place.
    cached: Vec<CacheSlot>,
    cached_len: usize,
    rhs: Vec<f64>,
    step: Vec<f64>,
    /// The loaded points of an iterate (scratch of the residual).
    loaded: Vec<usize>,
}

impl Newton {
    pub fn new(n: usize, tol_n: f64, max_iter: usize) -> Newton {
        Newton {
            tol_n,
            max_iter,
            delta: vec![0.0; n],
            resid: vec![0.0; n],
            slope: vec![0.0; n],
            mask: vec![false; n],
            cached: (0..CACHED_FACTORISATIONS)
                .map(|_| CacheSlot { mask: vec![false; n], act: Vec::with_capacity(n), lu: SmallLu::with_capacity(n) })
                .collect(),
            cached_len: 0,
            rhs: vec![0.0; n],
            step: vec![0.0; n],
            loaded: Vec::with_capacity(n),
        }
    }

    /// Solve in place: `f` holds the start guess and returns the solution.
    ///
    /// The Jacobian's rows of the points out of contact (δ ≤ 0, slope 0) are rows of the
    /// identity, so the Newton step there is `ΔF_I = −R_I` and only the active block is
    /// factorised: `J_AA ΔF_A = −R_A − J_AI ΔF_I` (the same step as the full system's).
    pub fn solve(&mut self, law: &PenaltyLaw, g: &[f64], h0: &Mat<f64>, f: &mut [f64]) -> NewtonStats {
        self.solve_by(|_| law, law.is_linear(), g, h0, f, 0..g.len())
    }

    /// [`Newton::solve`] with a law per point (`laws[i]`, e.g. a penalty per unit area times
    /// each point's tributary area).
    pub fn solve_each(&mut self, laws: &[PenaltyLaw], g: &[f64], h0: &Mat<f64>, f: &mut [f64]) -> NewtonStats {
        let linear = laws.iter().all(|l| l.is_linear());
        self.solve_by(|i| &laws[i], linear, g, h0, f, 0..g.len())
    }

    /// [`Newton::solve`] (with a law per point if `laws` is given) where only the points
    /// `rows` can touch: the others must start unloaded (`f` = 0) and be clear of the road by
    /// more than the forces' own displacement, as the general solve's points beyond its
    /// candidate margin are; they are then left out of every loop and keep `f` = 0. The forces
    /// are those of the full solve, to the bit.
    pub fn solve_on(&mut self, law: &PenaltyLaw, laws: Option<&[PenaltyLaw]>, g: &[f64], h0: &Mat<f64>, f: &mut [f64], rows: std::ops::Range<usize>) -> NewtonStats {
        // Without a cap no iterate is refused.
        self.solve_capped(law, laws, g, h0, f, rows, f64::INFINITY).expect("an infinite cap refuses no iterate")
    }

    /// [`Newton::solve_on`] over `rows` that leave out points unloaded at the start whose gap
    /// `g_i` is so far below the road that no forces summing (in absolute value) to at most
    /// `cap` can bring them in: `g_i + max_j |H₀_ij| cap ≤ 0` (the caller's contract). Each
    /// iterate's `Σ|F|` is checked against `cap`; while it holds, those points are out of
    /// contact in the solve over all rows too, at every iterate, and the forces are that
    /// solve's to the bit. `None` when an iterate exceeds `cap`: the caller solves again from
    /// its start guess over all rows.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_capped(&mut self, law: &PenaltyLaw, laws: Option<&[PenaltyLaw]>, g: &[f64], h0: &Mat<f64>, f: &mut [f64], rows: std::ops::Range<usize>, cap: f64) -> Option<NewtonStats> {
        match laws {
            Some(l) => {
                let linear = l.iter().all(|l| l.is_linear());
                self.solve_by_capped(|i| &l[i], linear, g, h0, f, rows, cap)
            }
            None => self.solve_by_capped(|_| law, law.is_linear(), g, h0, f, rows, cap),
        }
    }

    /// Forget the cached factorisations (the compliance `h0` changed, e.g. with the normals).
    pub fn clear_cache(&mut self) {
        self.cached_len = 0;
    }

    /// The solve, built for AVX2 and FMA where the CPU has them (the same operations in the
    /// same order, so the same bits: the residual's fused multiply-adds are `f64::mul_add` in
    /// the baseline build, and no sum is reordered).
    #[inline(always)]
    fn solve_by<'l>(&mut self, law: impl Fn(usize) -> &'l PenaltyLaw, linear: bool, g: &[f64], h0: &Mat<f64>, f: &mut [f64], rows: std::ops::Range<usize>) -> NewtonStats {
        // Without a cap no iterate is refused.
        self.solve_by_capped(law, linear, g, h0, f, rows, f64::INFINITY).expect("an infinite cap refuses no iterate")
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn solve_by_capped<'l>(&mut self, law: impl Fn(usize) -> &'l PenaltyLaw, linear: bool, g: &[f64], h0: &Mat<f64>, f: &mut [f64], rows: std::ops::Range<usize>, cap: f64) -> Option<NewtonStats> {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::has_avx2_fma() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { self.solve_avx2(law, linear, g, h0, f, rows, cap) };
        }
        self.solve_body(law, linear, g, h0, f, rows, cap)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn solve_avx2<'l>(&mut self, law: impl Fn(usize) -> &'l PenaltyLaw, linear: bool, g: &[f64], h0: &Mat<f64>, f: &mut [f64], rows: std::ops::Range<usize>, cap: f64) -> Option<NewtonStats> {
        self.solve_body(law, linear, g, h0, f, rows, cap)
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn solve_body<'l>(&mut self, law: impl Fn(usize) -> &'l PenaltyLaw, linear: bool, g: &[f64], h0: &Mat<f64>, f: &mut [f64], rows: std::ops::Range<usize>, cap: f64) -> Option<NewtonStats> {
        let n = g.len();
        // Beyond `rows` the points carry no force and stay clear (the caller's contract): their
        // residual, slope and step are 0, and the loops below run over `rows` alone.
        for i in (0..rows.start).chain(rows.end..n) {
            debug_assert!(f[i] == 0.0, "Newton::solve_on: point {i} is loaded outside the rows {rows:?}");
            self.delta[i] = g[i];
            self.resid[i] = 0.0;
            self.slope[i] = 0.0;
            self.mask[i] = false;
            self.step[i] = 0.0;
        }
        let mut it = 0;
        loop {
            // δ = g − H₀F (over the columns of the loaded points, on the rows that can touch),
            // R = F − p(δ).
            // The loaded columns four at a time: each δ_i is read and written once for the four,
            // and takes their terms in ascending order, as one column at a time would.
            self.delta[rows.clone()].copy_from_slice(&g[rows.clone()]);
            self.loaded.clear();
            self.loaded.extend(rows.clone().filter(|&j| f[j] != 0.0));
            // The points left out of `rows` stay clear while Σ|F| ≤ cap (NaN refuses too: the
            // solve over all rows then reports it).
            if cap.is_finite() && !(self.loaded.iter().map(|&j| f[j].abs()).sum::<f64>() <= cap) {
                return None;
            }
            let delta = &mut self.delta[rows.clone()];
            let col = |j: usize| &h0.col_as_slice(j)[rows.clone()];
            let mut four = self.loaded.chunks_exact(4);
            for q in four.by_ref() {
                let (c0, c1, c2, c3) = (col(q[0]), col(q[1]), col(q[2]), col(q[3]));
                // Negated, so that each term is one fused multiply-add `δ + c·(−f)`.
                let (f0, f1, f2, f3) = (-f[q[0]], -f[q[1]], -f[q[2]], -f[q[3]]);
                let m = delta.len();
                let (c0, c1, c2, c3) = (&c0[..m], &c1[..m], &c2[..m], &c3[..m]);
                for i in 0..m {
                    delta[i] = c3[i].mul_add(f3, c2[i].mul_add(f2, c1[i].mul_add(f1, c0[i].mul_add(f0, delta[i]))));
                }
            }
            for &j in four.remainder() {
                let fj = -f[j];
                for (d, h) in delta.iter_mut().zip(col(j)) {
                    *d = h.mul_add(fj, *d);
                }
            }
            let mut worst = 0.0f64;
            for i in rows.clone() {
                let s = self.delta[i];
                self.resid[i] = f[i] - law(i).force(s);
                self.slope[i] = law(i).slope(s);
                self.mask[i] = s > 0.0;
                worst = worst.max(self.resid[i].abs());
            }
            if !worst.is_finite() {
                return Some(NewtonStats { iterations: it, residual_n: worst, converged: false });
            }
            if worst <= self.tol_n {
                return Some(NewtonStats { iterations: it, residual_n: worst, converged: true });
            }
            if it >= self.max_iter {
                return Some(NewtonStats { iterations: it, residual_n: worst, converged: false });
            }
            it += 1;
            // Inactive points: ΔF_i = −R_i.
            for i in rows.clone() {
                self.step[i] = if self.mask[i] { 0.0 } else { -self.resid[i] };
            }
            let hit = if linear { self.cached[..self.cached_len].iter().position(|c| c.mask == self.mask) } else { None };
            if let Some(k) = hit {
                self.cached[..=k].rotate_right(1);
            } else {
                // Refill the least recent slot (the only one without caching), in place.
                self.cached_len = if linear { (self.cached_len + 1).min(CACHED_FACTORISATIONS) } else { 1 };
                self.cached[..self.cached_len].rotate_right(1);
                let slot = &mut self.cached[0];
                slot.mask.copy_from_slice(&self.mask);
                slot.act.clear();
                slot.act.extend(rows.clone().filter(|&i| self.mask[i]));
                let na = slot.act.len();
                // Every entry is written below.
                let j = slot.lu.matrix_to_fill(na);
                for (b, &cb) in slot.act.iter().enumerate() {
                    let col = h0.col_as_slice(cb);
                    for (a, &ra) in slot.act.iter().enumerate() {
                        j[a * na + b] = self.slope[ra] * col[ra];
                    }
                    j[b * na + b] += 1.0;
                }
                slot.lu.factor_body();
            }
            let CacheSlot { act, lu, .. } = &self.cached[0];
            if !act.is_empty() {
                // rhs_A = −R_A − s_A H₀[A, I] ΔF_I, `c_a = Σ_k H₀[a, k] ΔF_k` summed over the
                // moving inactive forces k in ascending order (usually none: they are 0 and stay
                // 0), column by column of H₀ into `rhs`.
                let c = &mut self.rhs[..act.len()];
                c.iter_mut().for_each(|v| *v = 0.0);
                for k in rows.clone() {
                    let dk = self.step[k];
                    if dk != 0.0 {
                        let col = h0.col_as_slice(k);
                        for (v, &i) in c.iter_mut().zip(act.iter()) {
                            *v += col[i] * dk;
                        }
                    }
                }
                for (a, &i) in act.iter().enumerate() {
                    self.rhs[a] = -self.resid[i] - self.slope[i] * self.rhs[a];
                }
                lu.solve_body(&mut self.rhs[..act.len()]);
                for (a, &i) in act.iter().enumerate() {
                    self.step[i] = self.rhs[a];
                }
            }
            for i in rows.clone() {
                f[i] += self.step[i];
            }
        }
    }
}

/// Dense LU with partial pivoting for the small active blocks of one contact step (tens of
/// unknowns), row-major, without the dispatch overhead a general library pays per call.
/// Reusable: [`SmallLu::matrix_mut`] hands out the n × n storage (within the capacity it was
/// made with, no allocation), [`SmallLu::factor`] factorises it in place, and the pivots are
/// kept as row swaps so that [`SmallLu::solve_in_place`] needs no scratch.
/// Checked against faer's solver in the tests.
#[derive(Debug, Clone)]
pub struct SmallLu {
    n: usize,
    lu: Vec<f64>,
    /// Row k was swapped with row `piv[k]` at elimination step k.
    piv: Vec<usize>,
}

impl SmallLu {
    /// Factorise the row-major n × n matrix `a`. A zero pivot leaves a zero there and the
    /// solve then returns non-finite values, which the Newton loop reports.
    pub fn new(n: usize, a: Vec<f64>) -> SmallLu {
        assert_eq!(a.len(), n * n, "SmallLu: matrix is not n × n");
        let mut lu = SmallLu { n, lu: a, piv: vec![0; n] };
        lu.factor();
        lu
    }

    /// Storage for matrices up to `n_max` × `n_max`, nothing factorised yet.
    pub fn with_capacity(n_max: usize) -> SmallLu {
        SmallLu { n: 0, lu: Vec::with_capacity(n_max * n_max), piv: Vec::with_capacity(n_max) }
    }

    /// The row-major n × n matrix to fill (zeroed), for [`SmallLu::factor`].
    pub fn matrix_mut(&mut self, n: usize) -> &mut [f64] {
        self.n = n;
        self.lu.clear();
        self.lu.resize(n * n, 0.0);
        self.piv.clear();
        self.piv.resize(n, 0);
        &mut self.lu
    }

    /// The row-major n × n matrix to fill, every entry of it, for [`SmallLu::factor`]: as
    /// [`SmallLu::matrix_mut`] without zeroing (the entries hold what was there before).
    pub fn matrix_to_fill(&mut self, n: usize) -> &mut [f64] {
        self.n = n;
        self.lu.resize(n * n, 0.0);
        self.piv.resize(n, 0);
        &mut self.lu[..n * n]
    }

    /// Factorise the matrix in place.
    pub fn factor(&mut self) {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::has_avx2() {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.factor_avx2() };
        }
        self.factor_body()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn factor_avx2(&mut self) {
        self.factor_body()
    }

    #[inline(always)]
    fn factor_body(&mut self) {
        let n = self.n;
        let a = &mut self.lu[..n * n];
        for k in 0..n {
            // The pivot: the last of the rows with the largest |a_ik| (as `Iterator::max_by`
            // with `total_cmp`, which on values without sign is the order of their bits).
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v.to_bits() >= best.to_bits() {
                    p = i;
                    best = v;
                }
            }
            self.piv[k] = p;
            if p != k {
                let (upper, lower) = a.split_at_mut(p * n);
                upper[k * n..k * n + n].swap_with_slice(&mut lower[..n]);
            }
            let (top, bottom) = a.split_at_mut((k + 1) * n);
            let piv = top[k * n + k];
            let rk = &top[k * n + k + 1..k * n + n];
            for row in bottom.chunks_exact_mut(n) {
                let l = row[k] / piv;
                row[k] = l;
                if l != 0.0 {
                    for (x, y) in row[k + 1..].iter_mut().zip(rk) {
                        *x -= l * y;
                    }
                }
            }
        }
    }

    /// Solve `A x = b` in place (`b` becomes `x`; its first n entries).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::has_avx2() {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.solve_in_place_avx2(b) };
        }
        self.solve_body(b)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn solve_in_place_avx2(&self, b: &mut [f64]) {
        self.solve_body(b)
    }

    #[inline(always)]
    fn solve_body(&self, b: &mut [f64]) {
        let n = self.n;
        let x = &mut b[..n];
        for (k, &p) in self.piv.iter().enumerate() {
            x.swap(k, p);
        }
        for i in 0..n {
            let row = &self.lu[i * n..i * n + i];
            let s: f64 = row.iter().zip(&x[..i]).map(|(l, v)| l * v).sum();
            x[i] -= s;
        }
        for i in (0..n).rev() {
            let row = &self.lu[i * n + i + 1..(i + 1) * n];
            let s: f64 = row.iter().zip(&x[i + 1..]).map(|(u, v)| u * v).sum();
            x[i] = (x[i] - s) / self.lu[i * n + i];
        }
    }
}
