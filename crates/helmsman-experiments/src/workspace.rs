//! Where the shipped files are: workspace-relative paths and their resolution. A leaf:
//! it depends on no other module of the crate.

use std::path::{Path, PathBuf};

/// Default LOS tuning file: the baseline row of every table and the default guide.
pub const LOS_CONFIG: &str = "configs/los.toml";
/// Default agent config of `helmsman train`.
pub const DEFAULT_AGENT: &str = "configs/agents/ddpg-thesis.toml";
/// Folder of the experiment configs (`<name>.toml`).
pub const EXPERIMENT_CONFIGS: &str = "configs/experiments";

/// Resolves a workspace-relative path: as given if it exists from the current folder,
/// else relative to the workspace root (found from the current folder upwards, or from
/// where this crate was built).
///
/// ```
/// use helmsman_experiments::workspace::{LOS_CONFIG, resolve};
/// assert!(resolve(std::path::Path::new(LOS_CONFIG)).is_file());
/// ```
#[must_use]
pub fn resolve(p: &Path) -> PathBuf {
    if p.is_absolute() || p.exists() {
        return p.to_path_buf();
    }
    let from_cwd = std::env::current_dir().ok().and_then(|cwd| {
        cwd.ancestors()
            .find(|a| a.join("configs").is_dir() && a.join("Cargo.toml").is_file())
            .map(|a| a.join(p))
    });
    from_cwd.unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(p))
}
