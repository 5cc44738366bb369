//! The Python stage of `cargo xtask test`: builds the wheel of the distribution
//! `helmsman-marine` (import name `helmsman`, `crates/helmsman-py`) into a virtual environment under `target/` and runs its
//! pytest suite there.
//!
//! The venv (`target/py-venv`) is created once with `python3 -m venv` (or
//! `$HELMSMAN_PYTHON`) and receives the pinned test requirements from PyPI; later runs
//! reuse it while the pins are unchanged. The wheel is rebuilt every run in the dev
//! profile (dependencies at opt-level 3), which reuses most of what the workspace's
//! test build compiled; cargo rebuilds only what changed. `cargo xtask bench trainers`
//! uses the same venv with a wheel of the release profile.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// The pinned Python requirements of the bindings' tests.
const REQUIREMENTS: &[&str] = &[
    "maturin==1.16.0",
    "numpy==2.4.6",
    "gymnasium==1.4.0",
    "pytest==9.2.0",
    // The README's example is checked with `mypy --strict` against the package's stubs.
    "mypy==2.4.1",
];

fn run(mut c: Command) -> Result<bool> {
    let st = c
        .status()
        .with_context(|| format!("could not start {:?}", c.get_program()))?;
    Ok(st.success())
}

/// The venv's interpreter, with the pinned requirements installed.
pub fn venv(root: &Path) -> Result<PathBuf> {
    let dir = root.join("target").join("py-venv");
    let python = dir.join("bin").join("python");
    if !python.exists() {
        let base = std::env::var("HELMSMAN_PYTHON").unwrap_or_else(|_| "python3".to_owned());
        let mut c = Command::new(&base);
        c.args(["-m", "venv"]).arg(&dir);
        if !run(c)? {
            bail!(
                "`{base} -m venv` failed; install python3 with venv (e.g. `apt-get install python3-venv`)"
            );
        }
    }
    let stamp = dir.join("helmsman-requirements.txt");
    let wanted = REQUIREMENTS.join("\n");
    if std::fs::read_to_string(&stamp).ok().as_deref() != Some(wanted.as_str()) {
        let mut c = Command::new(&python);
        c.args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
        ])
        .args(REQUIREMENTS);
        if !run(c)? {
            bail!(
                "pip could not install {REQUIREMENTS:?} into {}",
                dir.display()
            );
        }
        std::fs::write(&stamp, wanted).context("writing the venv's requirements stamp")?;
    }
    Ok(python)
}

/// Builds the wheel into `target/py-wheels` and installs it into the venv: in the dev
/// profile for the tests, in the release profile (`release`) for benchmarks.
pub fn install_wheel(root: &Path, python: &Path, release: bool) -> Result<bool> {
    let out = root.join("target").join("py-wheels");
    if out.exists() {
        std::fs::remove_dir_all(&out).context("clearing target/py-wheels")?;
    }
    let maturin = python.with_file_name("maturin");
    let mut c = Command::new(maturin);
    c.current_dir(root)
        .args(["build", "--quiet", "--manifest-path"])
        .arg(root.join("crates").join("helmsman-py").join("Cargo.toml"))
        .args(release.then_some("--release"))
        .arg("--interpreter")
        .arg(python)
        .arg("--out")
        .arg(&out);
    if !run(c)? {
        return Ok(false);
    }
    let wheel = std::fs::read_dir(&out)
        .context("reading target/py-wheels")?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|e| e == "whl"))
        .context("maturin wrote no wheel")?;
    let mut c = Command::new(python);
    c.args([
        "-m",
        "pip",
        "install",
        "--quiet",
        "--disable-pip-version-check",
        "--no-deps",
        "--force-reinstall",
    ])
    .arg(wheel);
    run(c)
}

/// Builds and installs the wheel, then runs `pytest crates/helmsman-py/tests`.
pub fn test(root: &Path) -> Result<ExitCode> {
    eprintln!("\n==> python: wheel of crates/helmsman-py into target/py-venv, then pytest");
    let python = venv(root)?;
    if !install_wheel(root, &python, false)? {
        return Ok(ExitCode::FAILURE);
    }
    let mut c = Command::new(&python);
    c.current_dir(root)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(root.join("crates").join("helmsman-py").join("tests"));
    Ok(if run(c)? {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
