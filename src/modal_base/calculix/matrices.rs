//! Readers of CalculiX's matrix outputs.
//!
//! * `JOB.dof` (matrix storage): one line `node.direction` per equation (free DOF), in
//!   equation order.
//! * `JOB.mas`, `JOB.sti` (matrix storage): `row col value` per line, 1-based equation
//!   numbers, the upper triangle including the diagonal. Every equation has its (positive)
//!   diagonal entry; a file without all of them is refused as incomplete.
//! * `JOB.eig` (`*FREQUENCY, STORAGE=YES`, binary, native endianness, 4-byte integers as in
//!   Debian's ccx 2.20): `int cyclic (0)`, `int hermitian`, `int perturbation`; if the
//!   perturbation flag is 1, the static state `vold` (4 doubles per node: temperature and
//!   three displacements); `int nev`; `double eigenvalues[nev]` (ω²); the stiffness and mass
//!   matrices in ccx's internal storage; and last the mass-normalised eigenvectors,
//!   `double z[nev][neq]`. The importer takes the eigenvalues and static state from the
//!   front and the eigenvectors from the end, and checks the sizes add up.

use super::CalculixError;
use crate::modal_base::CsrMatrix;
use std::path::Path;

fn perr(path: &Path, line: usize, message: impl Into<String>) -> CalculixError {
    CalculixError::Parse { path: path.to_path_buf(), line, message: message.into() }
}

/// A CalculiX text output within the input limits (line length, UTF-8), errors naming the line.
pub(crate) fn read_text(path: &Path) -> Result<String, CalculixError> {
    crate::files::limits::read_text(path, crate::files::limits::MAX_DATA_FILE_BYTES).map_err(|e| limit_error(path, e))
}

pub(crate) fn limit_error(path: &Path, e: crate::files::limits::LimitError) -> CalculixError {
    match e {
        crate::files::limits::LimitError::Io(source) => CalculixError::Io { path: path.to_path_buf(), source },
        other => match other.line() {
            Some(line) => perr(path, line, other.to_string()),
            None => CalculixError::File { path: path.to_path_buf(), message: other.to_string() },
        },
    }
}

/// Read a `.dof` file: `(node, direction 1..=3)` per equation.
pub fn read_dof(path: &Path) -> Result<Vec<(usize, u8)>, CalculixError> {
    parse_dof(&read_text(path)?, path)
}

/// Parse `.dof` text (see [`read_dof`]).
pub fn parse_dof(text: &str, path: &Path) -> Result<Vec<(usize, u8)>, CalculixError> {
    let mut out = Vec::new();
    for (li, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        let (n, d) = t.split_once('.').ok_or_else(|| perr(path, li + 1, format!("'{t}': expected node.direction")))?;
        let node: usize = n.parse().map_err(|_| perr(path, li + 1, format!("node '{n}' is not a whole number")))?;
        let dir: u8 = d.parse().map_err(|_| perr(path, li + 1, format!("direction '{d}' is not a whole number")))?;
        if node == 0 || !(1..=3).contains(&dir) {
            return Err(perr(path, li + 1, format!("'{t}': node must be ≥ 1 and direction 1, 2 or 3")));
        }
        out.push((node, dir));
    }
    if out.is_empty() {
        return Err(CalculixError::File { path: path.to_path_buf(), message: "no degrees of freedom".into() });
    }
    Ok(out)
}

/// Read a `.mas` / `.sti` upper triangle into a full symmetric CSR matrix of size `n`.
pub fn read_upper_triangle(path: &Path, n: usize) -> Result<CsrMatrix, CalculixError> {
    parse_upper_triangle(&read_text(path)?, path, n)
}

/// Parse `.mas` / `.sti` text (see [`read_upper_triangle`]).
pub fn parse_upper_triangle(text: &str, path: &Path, n: usize) -> Result<CsrMatrix, CalculixError> {
    let mut t: Vec<(usize, usize, f64)> = Vec::new();
    let mut diagonal = vec![false; n];
    for (li, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        let (Some(a), Some(b), Some(v)) = (it.next(), it.next(), it.next()) else {
            if line.trim().is_empty() {
                continue;
            }
            return Err(perr(path, li + 1, "expected 'row col value'"));
        };
        let i: usize = a.parse().map_err(|_| perr(path, li + 1, format!("row '{a}' is not a whole number")))?;
        let j: usize = b.parse().map_err(|_| perr(path, li + 1, format!("column '{b}' is not a whole number")))?;
        let v: f64 = v.parse().map_err(|_| perr(path, li + 1, format!("value '{v}' is not a number")))?;
        if i == 0 || j == 0 || i > n || j > n {
            return Err(perr(path, li + 1, format!("index ({i}, {j}) outside 1..={n}")));
        }
        if !v.is_finite() {
            return Err(perr(path, li + 1, "non-finite value"));
        }
        if i > j {
            return Err(perr(path, li + 1, format!("({i}, {j}) below the diagonal: expected the upper triangle")));
        }
        if i == j {
            if v <= 0.0 {
                return Err(perr(path, li + 1, format!("diagonal entry ({i}, {i}) = {v}: a mass or stiffness matrix has a positive diagonal")));
            }
            diagonal[i - 1] = true;
        }
        if v == 0.0 {
            continue;
        }
        t.push((i - 1, j - 1, v));
        if i != j {
            t.push((j - 1, i - 1, v));
        }
    }
    // Completeness: ccx writes every diagonal entry (positive for mass and stiffness), so a
    // missing one means a file cut short, or one that belongs to another job's .dof.
    if let Some(i) = diagonal.iter().position(|d| !d) {
        let have = diagonal.iter().filter(|d| **d).count();
        return Err(CalculixError::File {
            path: path.to_path_buf(),
            message: format!(
                "incomplete matrix: no diagonal entry for equation {} ({have} of the {n} equations of the .dof have one): the file is cut short, or belongs to another job",
                i + 1
            ),
        });
    }
    Ok(CsrMatrix::from_triplets(n, n, t))
}

/// What the importer takes from a `.eig` file.
#[derive(Debug, Clone)]
pub struct EigFile {
    /// ω² per mode, rad²/s².
    pub eigenvalues: Vec<f64>,
    /// Static displacement per node `[ux, uy, uz]` (perturbation steps), node index = number − 1.
    pub static_displacement: Option<Vec<[f64; 3]>>,
    /// Mass-normalised eigenvectors, `z[k][eq]`.
    pub vectors: Vec<Vec<f64>>,
}

/// Read a `.eig` file for a model of `n_nodes` nodes (all nodes, as in the `.frd`) and `neq`
/// equations.
pub fn read_eig(path: &Path, n_nodes: usize, neq: usize) -> Result<EigFile, CalculixError> {
    let b = crate::files::limits::read_bytes(path, crate::files::limits::MAX_DATA_FILE_BYTES).map_err(|e| limit_error(path, e))?;
    parse_eig(&b, path, n_nodes, neq)
}

/// Parse the bytes of a `.eig` file (see [`read_eig`]).
pub fn parse_eig(b: &[u8], path: &Path, n_nodes: usize, neq: usize) -> Result<EigFile, CalculixError> {
    let bad = |m: String| CalculixError::File { path: path.to_path_buf(), message: m };
    let int_at = |off: usize| -> Result<i32, CalculixError> {
        b.get(off..off + 4).map(|s| i32::from_ne_bytes(s.try_into().unwrap())).ok_or_else(|| bad(format!("truncated at byte {off}")))
    };
    let f64_at = |off: usize| -> Result<f64, CalculixError> {
        b.get(off..off + 8).map(|s| f64::from_ne_bytes(s.try_into().unwrap())).ok_or_else(|| bad(format!("truncated at byte {off}")))
    };
    if int_at(0)? != 0 {
        return Err(bad("cyclic-symmetry eigenvalue files are not supported".into()));
    }
    if int_at(4)? != 1 {
        return Err(bad("non-Hermitian (complex) eigenvalue files are not supported".into()));
    }
    let perturb = int_at(8)?;
    let mut off = 12;
    let static_displacement = match perturb {
        0 => None,
        1 => {
            let mut u = Vec::with_capacity(n_nodes);
            for i in 0..n_nodes {
                let o = off + 32 * i;
                u.push([f64_at(o + 8)?, f64_at(o + 16)?, f64_at(o + 24)?]);
            }
            off += 32 * n_nodes;
            Some(u)
        }
        p => return Err(bad(format!("perturbation flag {p} (expected 0 or 1): not a ccx 2.20 .eig file?"))),
    };
    let nev = int_at(off)?;
    if nev <= 0 || nev > 100_000 {
        return Err(bad(format!("{nev} eigenvalues at byte {off}: not a ccx 2.20 .eig file for {n_nodes} nodes?")));
    }
    let nev = nev as usize;
    off += 4;
    let mut eigenvalues = Vec::with_capacity(nev);
    for k in 0..nev {
        let v = f64_at(off + 8 * k)?;
        if !v.is_finite() {
            return Err(bad(format!("eigenvalue {} is not finite", k + 1)));
        }
        eigenvalues.push(v);
    }
    off += 8 * nev;
    let zlen = 8 * neq * nev;
    // The matrices between the eigenvalues and the vectors: at least the two diagonals.
    if b.len() < off + 16 * neq + zlen {
        return Err(bad(format!("{} bytes is too short for {nev} eigenvectors of {neq} equations", b.len())));
    }
    let between = b.len() - off - zlen - 16 * neq;
    if between % 16 != 0 {
        return Err(bad(format!("sizes do not add up for {neq} equations and {nev} modes (does the .dof belong to this job?)")));
    }
    let z0 = b.len() - zlen;
    let mut vectors = Vec::with_capacity(nev);
    for k in 0..nev {
        let mut v = Vec::with_capacity(neq);
        for e in 0..neq {
            let x = f64_at(z0 + 8 * (k * neq + e))?;
            if !x.is_finite() {
                return Err(bad(format!("mode {}: non-finite eigenvector entry {}", k + 1, e + 1)));
            }
            v.push(x);
        }
        vectors.push(v);
    }
    Ok(EigFile { eigenvalues, static_displacement, vectors })
}
