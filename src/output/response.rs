//! The tyre's response beyond the hub: the probes at the full sample rate (`probes.csv`) and
//! the whole tyre's displacement `u = Φη` at the frame rate (`response.npz`, numpy reads it
//! without this project).

use super::OutputError;
use crate::contact::simulate::{Frames, HubRecord};
use crate::files::npz::{to_npz_bytes, Member, NpyArray};
use crate::modal_base::ModalBase;
use std::path::Path;

/// `probes.csv`: `t_s` and one column `u_m@NODE_DIR` per probe label (`NODE:DIR`), one row
/// per step; `probes` is steps × labels, row-major.
pub fn write_probes_csv(path: &Path, labels: &[String], records: &[HubRecord], probes: &[f64]) -> Result<(), OutputError> {
    let np = labels.len();
    let mut text = String::from("t_s");
    for l in labels {
        text.push_str(&format!(",u_m@{}", l.replace(':', "_")));
    }
    text.push('\n');
    for (n, r) in records.iter().enumerate() {
        text.push_str(&format!("{:.9}", r.t_s));
        for p in 0..np {
            text.push_str(&format!(",{:.9e}", probes[n * np + p]));
        }
        text.push('\n');
    }
    crate::files::atomic::atomic_write(path, text.as_bytes()).map_err(OutputError::io(path))
}

/// `response.npz`: the frames' times `t_s` (frames), modal coordinates `eta` (frames × m),
/// the displacement of every DOF `u_m = Φη` (frames × DOFs), and the DOFs' `dof_node`,
/// `dof_kind` (as in the modal-base file).
pub fn write_response_npz(path: &Path, base: &ModalBase, frames: &Frames) -> Result<(), OutputError> {
    let (nf, m, nd) = (frames.t_s.len(), base.n_modes(), base.n_dofs());
    let mut u = vec![0.0; nf * nd];
    for f in 0..nf {
        base.displacement_into(&frames.eta[f * m..(f + 1) * m], &mut u[f * nd..(f + 1) * nd]);
    }
    let members = vec![
        ("t_s".to_string(), Member::Array(NpyArray::f64(vec![nf], frames.t_s.clone()))),
        ("eta".to_string(), Member::Array(NpyArray::f64(vec![nf, m], frames.eta.clone()))),
        ("u_m".to_string(), Member::Array(NpyArray::f64(vec![nf, nd], u))),
        ("dof_node".to_string(), Member::Array(NpyArray::i64(vec![nd], base.dofs.iter().map(|d| d.node as i64).collect()))),
        ("dof_kind".to_string(), Member::Array(NpyArray::i64(vec![nd], base.dofs.iter().map(|d| d.kind.code()).collect()))),
    ];
    crate::files::atomic::atomic_write(path, &to_npz_bytes(&members)).map_err(OutputError::io(path))
}
