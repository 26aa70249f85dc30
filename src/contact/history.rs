//! The Green's-function path's force history: `r_n = Σ_{j=1}^{L−1} h_j ΔF_{n−j}` for an
//! Nc × Nc matrix of discrete Green's functions `h_j` of length L, fed one step at a time
//! (`ΔF_n = F_n − F_s`, zero before the first step).
//!
//! [`DirectHistory`] sums it as written, O(Nc² L) per step: the slow oracle.
//! [`PartitionedHistory`] is a uniformly partitioned overlap-save convolution (block size B,
//! FFT size 2B) with a direct head: lags 1 … B−1 are summed directly each step; lags ≥ B are
//! split into partitions `p = 1 … P−1` of B lags, whose contribution to a whole block of B
//! outputs depends only on inputs of earlier blocks, so it is computed once per block in the
//! frequency domain, `Y_k = Σ_p H_p S_{k−p}` with `S_m = FFT([x_{m−1}; x_m])` and the last B
//! samples of `IFFT(Y_k)` kept. Cost per step ≈ Nc² (B + 4P) instead of Nc² L; the result equals
//! the direct sum to round-off (tested).

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex;
use std::sync::Arc;

/// A force-history convolver: call [`History::response`] for step n (uses ΔF up to n−1),
/// then [`History::push`] with ΔF_n.
pub trait History {
    fn response(&mut self, out: &mut [f64]);
    fn push(&mut self, df: &[f64]);
}

/// `out += h ΔF` for one lag's Nc × Nc block `h` (row-major).
#[inline]
fn add_lag(out: &mut [f64], h: &[f64], df: &[f64]) {
    let nc = df.len();
    for (a, o) in out.iter_mut().enumerate().take(nc) {
        *o += h[a * nc..(a + 1) * nc].iter().zip(df).map(|(h, f)| h * f).sum::<f64>();
    }
}

/// `Σ_{j≥1} h_j ΔF_{n−j}` summed directly over a ring of the last L−1 force vectors.
pub struct DirectHistory {
    nc: usize,
    len: usize,
    h: Vec<f64>,
    ring: Vec<f64>,
    /// Slot of ΔF_{n−1}.
    head: usize,
}

impl DirectHistory {
    /// `h[(j · Nc + a) · Nc + b]` for j = 0 … len−1.
    pub fn new(nc: usize, len: usize, h: &[f64]) -> DirectHistory {
        assert_eq!(h.len(), nc * nc * len, "Green's functions are not Nc × Nc × L");
        DirectHistory { nc, len, h: h.to_vec(), ring: vec![0.0; nc * len.max(1)], head: 0 }
    }
}

impl History for DirectHistory {
    fn response(&mut self, out: &mut [f64]) {
        let (nc, len) = (self.nc, self.len);
        out[..nc].iter_mut().for_each(|v| *v = 0.0);
        for j in 1..len {
            let slot = (self.head + len - (j - 1)) % len;
            let df = &self.ring[slot * nc..(slot + 1) * nc];
            if df.iter().all(|v| *v == 0.0) {
                continue;
            }
            add_lag(out, &self.h[j * nc * nc..(j + 1) * nc * nc], df);
        }
    }

    fn push(&mut self, df: &[f64]) {
        if self.len == 0 {
            return;
        }
        self.head = (self.head + 1) % self.len;
        let nc = self.nc;
        self.ring[self.head * nc..(self.head + 1) * nc].copy_from_slice(&df[..nc]);
    }
}

/// Uniformly partitioned overlap-save with a direct head (see the module doc).
pub struct PartitionedHistory {
    nc: usize,
    b: usize,
    /// Partitions p = 1 … parts−1 are in the frequency domain.
    parts: usize,
    /// Head lags 1 … B−1: `head_h[((j−1) · Nc + a) · Nc + b]`.
    head_h: Vec<f64>,
    /// The last B−1 force vectors, newest at `head_slot`.
    head_ring: Vec<f64>,
    head_slot: usize,
    /// `hspec[((p−1) · Nc + a) · Nc + b]` = FFT of lags pB … pB+B−1 of h(a, b), zero-padded to 2B.
    hspec: Vec<Vec<Complex<f64>>>,
    /// Input spectra of the last parts−1 blocks, newest first: `spec[age][b]`.
    spec: std::collections::VecDeque<Vec<Vec<Complex<f64>>>>,
    /// The block being filled and the previous one, channel-major (Nc × B).
    cur: Vec<f64>,
    prev: Vec<f64>,
    /// Position in the current block (outputs given so far).
    pos: usize,
    /// The tail's outputs for the current block, channel-major (Nc × B).
    tail: Vec<f64>,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    buf: Vec<f64>,
    acc: Vec<Complex<f64>>,
    /// The FFTs' scratch (so that a block allocates nothing).
    scratch_fwd: Vec<Complex<f64>>,
    scratch_inv: Vec<Complex<f64>>,
}

impl PartitionedHistory {
    /// Block size `b` ≥ 2; `h[(j · Nc + a) · Nc + b]` for j = 0 … len−1.
    pub fn new(nc: usize, len: usize, h: &[f64], b: usize) -> PartitionedHistory {
        assert_eq!(h.len(), nc * nc * len, "Green's functions are not Nc × Nc × L");
        assert!(b >= 2, "block size must be ≥ 2");
        let parts = len.div_ceil(b).max(1);
        let lag = |j: usize, a: usize, c: usize| if j < len { h[(j * nc + a) * nc + c] } else { 0.0 };
        let mut head_h = vec![0.0; (b - 1) * nc * nc];
        for j in 1..b {
            for a in 0..nc {
                for c in 0..nc {
                    head_h[((j - 1) * nc + a) * nc + c] = lag(j, a, c);
                }
            }
        }
        let mut planner = RealFftPlanner::<f64>::new();
        let r2c = planner.plan_fft_forward(2 * b);
        let c2r = planner.plan_fft_inverse(2 * b);
        let mut hspec = Vec::with_capacity(parts.saturating_sub(1) * nc * nc);
        let mut buf = vec![0.0; 2 * b];
        for p in 1..parts {
            for a in 0..nc {
                for c in 0..nc {
                    buf.iter_mut().for_each(|v| *v = 0.0);
                    for q in 0..b {
                        buf[q] = lag(p * b + q, a, c);
                    }
                    let mut s = r2c.make_output_vec();
                    r2c.process(&mut buf, &mut s).expect("FFT sizes are fixed");
                    hspec.push(s);
                }
            }
        }
        let zero_spec = vec![vec![Complex::new(0.0, 0.0); b + 1]; nc];
        let spec = std::iter::repeat_n(zero_spec, parts.saturating_sub(1)).collect();
        PartitionedHistory {
            nc,
            b,
            parts,
            head_h,
            head_ring: vec![0.0; nc * (b - 1)],
            head_slot: 0,
            hspec,
            spec,
            cur: vec![0.0; nc * b],
            prev: vec![0.0; nc * b],
            pos: 0,
            tail: vec![0.0; nc * b],
            r2c: r2c.clone(),
            c2r: c2r.clone(),
            buf,
            acc: vec![Complex::new(0.0, 0.0); b + 1],
            scratch_fwd: r2c.make_scratch_vec(),
            scratch_inv: c2r.make_scratch_vec(),
        }
    }

    /// A block is complete: its spectrum joins the delay line and the next block's tail is
    /// computed.
    fn finish_block(&mut self) {
        let (nc, b) = (self.nc, self.b);
        if self.parts > 1 {
            // The oldest block's spectra are overwritten with the newest (no allocation).
            let mut newest = self.spec.pop_back().expect("parts > 1 keeps parts − 1 spectra");
            for (c, s) in newest.iter_mut().enumerate() {
                self.buf[..b].copy_from_slice(&self.prev[c * b..(c + 1) * b]);
                self.buf[b..].copy_from_slice(&self.cur[c * b..(c + 1) * b]);
                self.r2c.process_with_scratch(&mut self.buf, s, &mut self.scratch_fwd).expect("FFT sizes are fixed");
            }
            self.spec.push_front(newest);
            let scale = 1.0 / (2 * b) as f64;
            for a in 0..nc {
                self.acc.iter_mut().for_each(|v| *v = Complex::new(0.0, 0.0));
                for p in 1..self.parts {
                    let s = &self.spec[p - 1];
                    for c in 0..nc {
                        let hs = &self.hspec[((p - 1) * nc + a) * nc + c];
                        for ((y, h), x) in self.acc.iter_mut().zip(hs).zip(&s[c]) {
                            *y += h * x;
                        }
                    }
                }
                // realfft wants the DC and Nyquist bins real.
                self.acc[0].im = 0.0;
                self.acc[b].im = 0.0;
                self.c2r.process_with_scratch(&mut self.acc, &mut self.buf, &mut self.scratch_inv).expect("FFT sizes are fixed");
                for i in 0..b {
                    self.tail[a * b + i] = self.buf[b + i] * scale;
                }
            }
        }
        std::mem::swap(&mut self.prev, &mut self.cur);
        self.pos = 0;
    }
}

impl History for PartitionedHistory {
    fn response(&mut self, out: &mut [f64]) {
        let (nc, b) = (self.nc, self.b);
        for a in 0..nc {
            out[a] = if self.parts > 1 { self.tail[a * b + self.pos] } else { 0.0 };
        }
        for j in 1..b {
            let slot = (self.head_slot + (b - 1) - (j - 1)) % (b - 1);
            let df = &self.head_ring[slot * nc..(slot + 1) * nc];
            if df.iter().all(|v| *v == 0.0) {
                continue;
            }
            add_lag(out, &self.head_h[(j - 1) * nc * nc..j * nc * nc], df);
        }
    }

    fn push(&mut self, df: &[f64]) {
        let (nc, b) = (self.nc, self.b);
        self.head_slot = (self.head_slot + 1) % (b - 1);
        self.head_ring[self.head_slot * nc..(self.head_slot + 1) * nc].copy_from_slice(&df[..nc]);
        for c in 0..nc {
            self.cur[c * b + self.pos] = df[c];
        }
        self.pos += 1;
        if self.pos == b {
            self.finish_block();
        }
    }
}

/// The force-history convolver for these Green's functions: partitioned overlap-save with a
/// block of about √(4L) (a power of two), or the direct sum when L is too short to gain.
pub fn history_for(g: &crate::frequency::GreenFunctions) -> Box<dyn History + Send> {
    let (nc, len) = (g.n_points, g.len);
    let b = ((4.0 * len as f64).sqrt().ceil() as usize).next_power_of_two().clamp(8, 256);
    if len <= 2 * b {
        Box::new(DirectHistory::new(nc, len, &g.data))
    } else {
        Box::new(PartitionedHistory::new(nc, len, &g.data, b))
    }
}
