//! Where the shipped files are: workspace-relative paths and their resolution. A leaf:
//! it depends on no other module of the crate.

use std::path::{Path, PathBuf};

/// Default LOS tuning file: the baseline row of every table and the default guide.
pub const LOS_CONFIG: &str = "configs/los.toml";
/// Default agent config of `helmsman train`.
pub const DEFAULT_AGENT: &str = "configs/agents/ddpg-thesis.toml";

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

/// Where an output path of a command goes: as given when absolute; else relative to the
/// workspace root found from the current folder upwards (`results/…` of the checkout
/// one works in), or, outside any workspace, relative to the current folder — never into
/// the checkout the binary was built in, as an input's [`resolve`] may fall back to.
#[must_use]
pub fn output(p: &Path) -> PathBuf {
    match std::env::current_dir() {
        Ok(cwd) => output_in(&cwd, p),
        Err(_) => p.to_path_buf(),
    }
}

/// [`output`] seen from the folder `cwd`.
#[must_use]
pub fn output_in(cwd: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        return p.to_path_buf();
    }
    cwd.ancestors()
        .find(|a| a.join("configs").is_dir() && a.join("Cargo.toml").is_file())
        .map_or_else(|| cwd.join(p), |root| root.join(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_go_to_the_workspace_one_works_in_or_the_current_folder() {
        let outside = std::env::temp_dir().join(format!("helmsman-out-{}", std::process::id()));
        std::fs::create_dir_all(&outside).expect("temp");
        let rel = Path::new("results/straight-line");
        assert_eq!(output_in(&outside, rel), outside.join(rel));
        assert_ne!(
            output_in(&outside, rel),
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../..")
                .join(rel),
            "never the checkout the binary was built in"
        );
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let inside = root.join("crates").join("helmsman-path");
        assert_eq!(output_in(&inside, rel), root.join(rel));
        assert_eq!(output_in(&outside, &outside.join("x")), outside.join("x"));
        let _ = std::fs::remove_dir_all(&outside);
    }
}
