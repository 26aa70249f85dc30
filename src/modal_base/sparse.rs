//! A minimal compressed-sparse-row matrix for mass and stiffness matrices (full storage).

use faer::{Mat, MatRef};

/// Compressed sparse row matrix, full (not triangular) storage.
#[derive(Debug, Clone, PartialEq)]
pub struct CsrMatrix {
    pub nrows: usize,
    pub ncols: usize,
    /// Row pointers, `nrows + 1` entries.
    pub indptr: Vec<usize>,
    /// Column index of each stored value.
    pub indices: Vec<usize>,
    pub data: Vec<f64>,
}

impl CsrMatrix {
    /// From a dense matrix, keeping entries with |a_ij| > 0.
    pub fn from_dense(a: MatRef<'_, f64>) -> CsrMatrix {
        let mut indptr = vec![0];
        let mut indices = Vec::new();
        let mut data = Vec::new();
        for i in 0..a.nrows() {
            for j in 0..a.ncols() {
                let v = a[(i, j)];
                if v != 0.0 {
                    indices.push(j);
                    data.push(v);
                }
            }
            indptr.push(indices.len());
        }
        CsrMatrix { nrows: a.nrows(), ncols: a.ncols(), indptr, indices, data }
    }

    /// From (row, col, value) triplets; duplicates are summed.
    pub fn from_triplets(nrows: usize, ncols: usize, mut t: Vec<(usize, usize, f64)>) -> CsrMatrix {
        t.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
        let mut indptr = vec![0usize; nrows + 1];
        let mut indices = Vec::with_capacity(t.len());
        let mut data: Vec<f64> = Vec::with_capacity(t.len());
        let mut last: Option<(usize, usize)> = None;
        for (i, j, v) in t {
            assert!(i < nrows && j < ncols, "triplet ({i}, {j}) outside {nrows}×{ncols}");
            if last == Some((i, j)) {
                *data.last_mut().unwrap() += v;
            } else {
                indices.push(j);
                data.push(v);
                indptr[i + 1] += 1;
                last = Some((i, j));
            }
        }
        for i in 0..nrows {
            indptr[i + 1] += indptr[i];
        }
        CsrMatrix { nrows, ncols, indptr, indices, data }
    }

    /// Dense copy.
    pub fn to_dense(&self) -> Mat<f64> {
        let mut a = Mat::zeros(self.nrows, self.ncols);
        for i in 0..self.nrows {
            for p in self.indptr[i]..self.indptr[i + 1] {
                a[(i, self.indices[p])] += self.data[p];
            }
        }
        a
    }

    /// y = A x.
    #[track_caller]
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        assert_eq!(x.len(), self.ncols);
        (0..self.nrows)
            .map(|i| (self.indptr[i]..self.indptr[i + 1]).map(|p| self.data[p] * x[self.indices[p]]).sum())
            .collect()
    }

    /// Y = A X.
    #[track_caller]
    pub fn mul_mat(&self, x: MatRef<'_, f64>) -> Mat<f64> {
        assert_eq!(x.nrows(), self.ncols);
        let mut y = Mat::zeros(self.nrows, x.ncols());
        for j in 0..x.ncols() {
            for i in 0..self.nrows {
                let mut s = 0.0;
                for p in self.indptr[i]..self.indptr[i + 1] {
                    s += self.data[p] * x[(self.indices[p], j)];
                }
                y[(i, j)] = s;
            }
        }
        y
    }

    /// Check the structure (pointers monotone, indices in range), for data read from files.
    pub fn check(&self) -> Result<(), String> {
        if self.indptr.len() != self.nrows + 1 || self.indptr[0] != 0 {
            return Err(format!("indptr must have {} entries starting at 0", self.nrows + 1));
        }
        if self.indptr.windows(2).any(|w| w[1] < w[0]) || *self.indptr.last().unwrap() != self.data.len() {
            return Err("indptr must be non-decreasing and end at the number of values".into());
        }
        if self.indices.len() != self.data.len() {
            return Err("indices and data differ in length".into());
        }
        if self.indices.iter().any(|&j| j >= self.ncols) {
            return Err("column index out of range".into());
        }
        if self.data.iter().any(|v| !v.is_finite()) {
            return Err("non-finite matrix entry".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triplets_sum_duplicates_and_match_dense_product() {
        let a = CsrMatrix::from_triplets(3, 3, vec![(0, 0, 1.0), (2, 1, 2.0), (0, 0, 0.5), (1, 2, -3.0)]);
        let d = a.to_dense();
        assert_eq!(d[(0, 0)], 1.5);
        assert_eq!(d[(2, 1)], 2.0);
        assert_eq!(d[(1, 2)], -3.0);
        let x = [1.0, 2.0, 3.0];
        let y = a.mul_vec(&x);
        let expected = [1.5, -9.0, 4.0];
        assert_eq!(y, expected, "got {y:?}, expected {expected:?}");
        assert!(a.check().is_ok());
        let b = CsrMatrix::from_dense(d.as_ref());
        assert_eq!(b.to_dense(), d);
    }
}
