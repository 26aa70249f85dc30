//! One sampled coordinate axis (s along the road, or z across it): uniform or not.

/// Sample positions along one axis, strictly increasing, at least two.
#[derive(Debug, Clone, PartialEq)]
pub enum Axis {
    /// `first + i·step`, `i = 0..n`.
    Uniform { first: f64, step: f64, n: usize },
    /// Explicit positions (strictly increasing).
    Nodes(Vec<f64>),
}

/// Relative tolerance under which explicit positions count as uniformly spaced.
const UNIFORM_REL_TOL: f64 = 1e-6;

/// [`Axis::locate`] on a uniform axis (`n` nodes from `first`, `step` apart): the cell and the
/// fraction in it, `x` clamped to the axis.
#[inline(always)]
pub fn locate_uniform(x: f64, first: f64, step: f64, n: usize) -> (usize, f64) {
    let f = (x - first) / step;
    if !(f > 0.0) {
        // also catches NaN: hold the first value
        return (0, 0.0);
    }
    // ⌊f⌋ ≥ n − 1 exactly when f ≥ n − 1 (an integer, exact in f64): hold the last value.
    if f >= (n - 1) as f64 {
        return (n - 2, 1.0);
    }
    // SAFETY: 0 < f < n − 1 ≤ usize::MAX, finite, so its truncation fits (as `f as usize`,
    // without the saturating checks).
    let i: usize = unsafe { f.to_int_unchecked() };
    (i, f - i as f64)
}

impl Axis {
    /// A uniform axis when `x` is evenly spaced (to 1e-6 of the step), else explicit nodes.
    /// The caller guarantees `x.len() >= 2` and strictly increasing values.
    pub fn from_positions(x: Vec<f64>) -> Axis {
        let n = x.len();
        debug_assert!(n >= 2);
        let step = (x[n - 1] - x[0]) / (n - 1) as f64;
        let uniform = x.iter().enumerate().all(|(i, &v)| (v - (x[0] + i as f64 * step)).abs() <= UNIFORM_REL_TOL * step);
        if uniform {
            Axis::Uniform { first: x[0], step, n }
        } else {
            Axis::Nodes(x)
        }
    }

    pub fn len(&self) -> usize {
        match self {
            Axis::Uniform { n, .. } => *n,
            Axis::Nodes(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    #[inline]
    pub fn first(&self) -> f64 {
        match self {
            Axis::Uniform { first, .. } => *first,
            Axis::Nodes(v) => v[0],
        }
    }

    #[inline]
    pub fn last(&self) -> f64 {
        match self {
            Axis::Uniform { first, step, n } => first + step * (*n - 1) as f64,
            Axis::Nodes(v) => v[v.len() - 1],
        }
    }

    /// Position of node `i`.
    #[inline]
    pub fn node(&self, i: usize) -> f64 {
        match self {
            Axis::Uniform { first, step, .. } => first + step * i as f64,
            Axis::Nodes(v) => v[i],
        }
    }

    /// Mean spacing `(last − first)/(n − 1)`.
    pub fn mean_step(&self) -> f64 {
        (self.last() - self.first()) / (self.len() - 1) as f64
    }

    /// The cell `i` (between nodes `i` and `i+1`) holding `x`, and the fraction in it, with `x`
    /// clamped to the axis (so outside the range the end value is held: fraction 0 or 1).
    #[inline]
    pub fn locate(&self, x: f64) -> (usize, f64) {
        match self {
            Axis::Uniform { first, step, n } => locate_uniform(x, *first, *step, *n),
            Axis::Nodes(v) => {
                let n = v.len();
                if !(x > v[0]) {
                    return (0, 0.0);
                }
                if x >= v[n - 1] {
                    return (n - 2, 1.0);
                }
                // first index with v[k] > x, minus one
                let k = v.partition_point(|&p| p <= x) - 1;
                (k, (x - v[k]) / (v[k + 1] - v[k]))
            }
        }
    }

    /// Width of cell `i`.
    #[inline]
    pub fn cell_width(&self, i: usize) -> f64 {
        match self {
            Axis::Uniform { step, .. } => *step,
            Axis::Nodes(v) => v[i + 1] - v[i],
        }
    }

    /// Calls `f` with the breakpoints of `[a, b]` (clamped to the axis): `a`, every node strictly
    /// inside, `b`, each with its trapezoid weight. The trapezoid rule on these points is exact
    /// for a function linear between nodes, and the maximum of such a function over `[a, b]` is
    /// attained at one of them. `a == b` gives the single point with weight 1.
    pub fn for_each_break(&self, a: f64, b: f64, mut f: impl FnMut(f64, f64)) {
        let (lo, hi) = (self.first(), self.last());
        let a = a.clamp(lo, hi);
        let b = b.clamp(lo, hi).max(a);
        if b - a <= 0.0 {
            f(a, 1.0);
            return;
        }
        // first node strictly greater than a
        let (ia, _) = self.locate(a);
        let mut k = ia + 1;
        let n = self.len();
        let mut prev = a;
        let mut cur = a;
        let mut first = true;
        loop {
            let next = if k < n && self.node(k) < b {
                let p = self.node(k);
                k += 1;
                p
            } else {
                b
            };
            let w = if first { (next - cur) / 2.0 } else { (next - prev) / 2.0 };
            f(cur, w);
            first = false;
            if cur >= b {
                break;
            }
            prev = cur;
            cur = next;
            if cur >= b {
                f(b, (b - prev) / 2.0);
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn breakpoints_integrate_piecewise_linear_exactly() {
        let ax = Axis::Uniform { first: 0.0, step: 0.1, n: 11 };
        let mut pts = vec![];
        ax.for_each_break(0.05, 0.37, |x, w| pts.push((x, w)));
        let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
        assert_eq!(xs.len(), 5, "{xs:?}");
        let wsum: f64 = pts.iter().map(|p| p.1).sum();
        assert!((wsum - 0.32).abs() < 1e-12, "{wsum}");
        let nodes = Axis::Nodes(vec![0.0, 0.5, 0.6, 2.0]);
        let mut s = 0.0;
        nodes.for_each_break(0.1, 1.9, |x, w| s += w * x);
        // ∫ x dx over [0.1, 1.9]
        assert!((s - (1.9f64.powi(2) - 0.01) / 2.0).abs() < 1e-12, "{s}");
        let mut one = vec![];
        ax.for_each_break(0.3, 0.3, |x, w| one.push((x, w)));
        assert_eq!(one, vec![(0.3, 1.0)]);
    }

    #[test]
    fn locate_clamps_and_finds_cells() {
        let ax = Axis::Uniform { first: 1.0, step: 0.5, n: 5 };
        assert_eq!(ax.locate(0.0), (0, 0.0));
        assert_eq!(ax.locate(9.0), (3, 1.0));
        let (i, f) = ax.locate(2.25);
        assert_eq!(i, 2);
        assert!((f - 0.5).abs() < 1e-12);
        let nodes = Axis::Nodes(vec![0.0, 1.0, 3.0]);
        let (i, f) = nodes.locate(2.0);
        assert_eq!(i, 1);
        assert!((f - 0.5).abs() < 1e-12);
        assert_eq!(nodes.locate(f64::NAN), (0, 0.0));
    }
}
