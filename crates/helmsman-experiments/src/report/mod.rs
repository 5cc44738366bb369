//! Reports: Markdown/CSV tables, provenance stamps, trajectory files and SVG figures,
//! written from the results of [`crate::evaluation`] and the records of
//! [`crate::run_store`]. Nothing here trains or evaluates.

pub mod combined;
pub mod figures;
pub mod folder;
pub mod provenance;
pub mod suite;
pub mod table;

pub use folder::FolderWriter;
pub use table::Table;

use helmsman_env::EvalResult;
use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Result, write_err};

/// Writes a text file atomically (temporary file, fsync, rename), creating its folder:
/// a kill or Ctrl-C leaves the old table or the new one, never a cut one. The temporary
/// files that killed writers left in the folder are removed first.
///
/// # Errors
/// [`crate::Error::Write`] naming the file.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(write_err(dir))?;
        helmsman_ddpg::checkpoint::remove_stale_temp_files(dir, false);
    }
    helmsman_ddpg::checkpoint::write_atomic(path, text.as_bytes()).map_err(|e| match e {
        helmsman_ddpg::DdpgError::Io { source, .. } => write_err(path)(source),
        other => crate::Error::Agent {
            what: "could not write",
            path: path.to_path_buf(),
            source: other,
        },
    })
}

/// The folder beside result folder `out` where a command keeps the work an interrupted
/// run had finished: `.<name>.helmsman-partial`.
#[must_use]
pub fn partial_dir(out: &Path) -> std::path::PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!(".{name}.helmsman-partial"))
}

/// Removes a folder and everything in it; one that is not there is fine.
///
/// # Errors
/// [`crate::Error::Write`] when the folder exists and cannot be removed.
pub fn remove_folder(dir: &Path) -> Result<()> {
    match std::fs::remove_dir_all(dir) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(write_err(dir)(e)),
        _ => Ok(()),
    }
}

/// Writes an evaluation trajectory as CSV (SI units, radians) under `provenance`'s
/// comment lines.
///
/// # Errors
/// [`crate::Error::Write`].
pub fn write_trajectory(path: &Path, res: &EvalResult, provenance: &str) -> Result<()> {
    let mut s = String::from(provenance);
    s.push_str("t,x,y,psi,u,v,r,speed,chi,x_e,y_e,gamma_p,delta,delta_c,n,ssec,reward,gaussian\n");
    for p in &res.trajectory {
        let row = [
            p.t, p.x, p.y, p.psi, p.u, p.v, p.r, p.speed, p.chi, p.x_e, p.y_e, p.gamma_p, p.delta,
            p.delta_c, p.n, p.ssec, p.reward, p.gaussian,
        ];
        let cells: Vec<String> = row.iter().map(ToString::to_string).collect();
        let _ = writeln!(s, "{}", cells.join(","));
    }
    write_text(path, &s)
}
