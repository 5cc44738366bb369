//! The packaging stage of `cargo xtask test`: every publishable crate must package on
//! its own, as it would be uploaded, so that its manifest, README and sources stand
//! without the repository around them.
//!
//! `cargo package` of several workspace crates at once resolves the unpublished
//! siblings from the packages it has just built (a local registry under
//! `target/package-verify/package/`), so crates that depend on each other package together.
//!
//! Every crate is packaged **with** the verification build (each `.crate` unpacked and
//! compiled alone, which catches a file the package leaves out, e.g. an `include_str!`
//! of a path outside the crate), with `--no-default-features`: the crates that link
//! libtorch (`helmsman-ddpg`'s `torch`, `helmsman-experiments`' `ddpg`) are then verified
//! in their build without it, so the verification never compiles libtorch's C++
//! bindings again; their full build is compiled by the workspace build of the steps
//! before.
//!
//! Cargo takes a registry's crates to be immutable, and the local registry's crates
//! change with every commit, so two caches would verify against an earlier commit's
//! sources; [`check`] clears both of [`CRATES`] before it packages:
//! - cargo unpacks each crate into `$CARGO_HOME/registry/src/<registry>/NAME-VERSION/`
//!   and uses that folder, when it exists, without looking at the `.crate` again (the
//!   registry's folder is named after the checkout's path, so a CI machine that keeps
//!   `$CARGO_HOME` meets the previous run's copy);
//! - a crate from a registry is fingerprinted by its version only, so its compiled
//!   library is never rebuilt. The verification therefore builds in its own target
//!   folder, `target/package-verify/` (the third-party crates there are compiled once
//!   and reused), where the fingerprints of [`CRATES`] are removed before each run.

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The crates packaged and verified: every crate of the workspace but the Python
/// bindings (built by maturin) and xtask.
pub const CRATES: &[&str] = &[
    "helmsman-frames",
    "helmsman-vessel",
    "helmsman-path",
    "helmsman-los",
    "helmsman-env",
    "helmsman-rl",
    "helmsman-ars",
    "helmsman-plot",
    "helmsman-ddpg",
    "helmsman-experiments",
];

/// Packages and verifies [`CRATES`] together (unpublished siblings resolve from the
/// packages just built), without default features.
pub fn check(root: &Path) -> Result<ExitCode> {
    super::step(&format!(
        "cargo package --no-default-features (verified): {}",
        CRATES.join(", ")
    ));
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root.join("target"), PathBuf::from)
        .join("package-verify");
    clear_earlier_packages(&target)?;
    let mut c = super::cargo_plain(root);
    c.args([
        "package",
        "--quiet",
        "--allow-dirty",
        "--no-default-features",
    ]);
    c.arg("--target-dir").arg(&target);
    for name in CRATES {
        c.args(["--package", name]);
    }
    let code = super::status(c)?;
    if code != ExitCode::SUCCESS {
        eprintln!("xtask: a crate does not package on its own (see above)");
    }
    Ok(code)
}

/// Cargo's home folder: `$CARGO_HOME`, else `$HOME/.cargo`.
fn cargo_home() -> Option<PathBuf> {
    std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")))
}

/// Whether a folder name is `NAME-SUFFIX` of one of [`CRATES`], the suffix a version
/// (`registry/src/*/helmsman-env-0.1.0`) or a hash (`.fingerprint/helmsman-env-0bb97f6c`),
/// both of which start with a hexadecimal digit.
fn is_crate_folder(folder: &str) -> bool {
    CRATES.iter().any(|name| {
        folder
            .strip_prefix(name)
            .and_then(|rest| rest.strip_prefix('-'))
            .is_some_and(|suffix| suffix.starts_with(|c: char| c.is_ascii_hexdigit()))
    })
}

/// Removes the folders of [`CRATES`] ([`is_crate_folder`]) inside `dir` and returns
/// them. A missing `dir` is not an error.
fn remove_crate_folders(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    for path in subfolders(dir)? {
        if path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(is_crate_folder)
        {
            std::fs::remove_dir_all(&path)
                .with_context(|| format!("removing {}", path.display()))?;
            removed.push(path);
        }
    }
    removed.sort();
    Ok(removed)
}

/// The folders inside `dir`; none when `dir` does not exist.
fn subfolders(dir: &Path) -> Result<Vec<PathBuf>> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut folders = Vec::new();
    for entry in entries {
        let path = entry
            .with_context(|| format!("reading {}", dir.display()))?
            .path();
        if path.is_dir() {
            folders.push(path);
        }
    }
    Ok(folders)
}

/// Clears what cargo would reuse of an earlier packaging (see the module's docs): the
/// unpacked copies under `$CARGO_HOME/registry/src/*/` and the fingerprints in the
/// verification's target folder `target`.
fn clear_earlier_packages(target: &Path) -> Result<()> {
    if let Some(home) = cargo_home() {
        for registry in subfolders(&home.join("registry").join("src"))? {
            remove_crate_folders(&registry)?;
        }
    }
    remove_crate_folders(&target.join("debug").join(".fingerprint"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_folders_of_the_packaged_crates_are_named() {
        assert!(is_crate_folder("helmsman-env-0.1.0"));
        assert!(is_crate_folder("helmsman-env-0bb97f6ccbe13d7f"));
        assert!(is_crate_folder("helmsman-experiments-12.0.3"));
        assert!(!is_crate_folder("helmsman-envy-0.1.0"));
        assert!(!is_crate_folder("helmsman-env"));
        assert!(!is_crate_folder("helmsman-env-x"));
        assert!(!is_crate_folder("helmsman-py-0.1.0"));
        assert!(!is_crate_folder("serde-1.0.0"));
    }

    #[test]
    fn the_folders_of_the_packaged_crates_are_removed_and_others_kept() {
        let dir = std::env::temp_dir().join(format!("xtask-package-{}", std::process::id()));
        for sub in [
            "helmsman-env-0.1.0/src",
            "helmsman-ddpg-9757ce78",
            "serde-1.0.230",
        ] {
            std::fs::create_dir_all(dir.join(sub)).unwrap();
        }
        std::fs::write(dir.join("helmsman-env-0.1.0/src/lib.rs"), "old").unwrap();
        std::fs::write(dir.join("helmsman-frames-0.1.0"), "a file, not a folder").unwrap();
        let removed = remove_crate_folders(&dir).unwrap();
        assert_eq!(
            removed,
            vec![
                dir.join("helmsman-ddpg-9757ce78"),
                dir.join("helmsman-env-0.1.0")
            ]
        );
        assert!(dir.join("serde-1.0.230").is_dir());
        assert!(dir.join("helmsman-frames-0.1.0").is_file());
        assert!(remove_crate_folders(&dir).unwrap().is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(remove_crate_folders(&dir).unwrap().is_empty());
    }
}
