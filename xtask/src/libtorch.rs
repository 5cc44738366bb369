//! Provisioning of the libtorch that `tch` links against.
//!
//! Resolution order:
//! 1. `LIBTORCH` set by the user: used as is, after checking its version.
//! 2. `target/libtorch` inside the workspace, when a previous run completed it
//!    (a `.helmsman-libtorch` marker is written last, inside the staging folder).
//! 3. Otherwise a CPU-capable libtorch is installed from PyPI with
//!    `python3 -m pip install --no-deps --target ...` into a staging folder that is
//!    renamed into place only when complete, so an interrupted or failed install
//!    leaves nothing half-made behind.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The PyTorch release that `tch 0.27` is built for.
pub const TORCH_VERSION: &str = "2.15.0";
/// Wheels installed next to torch: libtorch_cpu needs libcudart.so.13 and libcupti.so.13.
const EXTRA_WHEELS: &[&str] = &["nvidia-cuda-runtime==13.2.86", "nvidia-cuda-cupti==13.2.86"];
const MARKER: &str = ".helmsman-libtorch";

/// A libtorch ready to build and run against.
pub struct Libtorch {
    /// The folder `LIBTORCH` points to (holds `lib/` and `include/`).
    pub dir: PathBuf,
    /// Version string as found in the installation.
    pub version: String,
    /// Extra folders holding shared libraries libtorch needs at run time.
    extra_lib_dirs: Vec<PathBuf>,
}

impl Libtorch {
    /// Environment for every cargo invocation. Built the same way every time so
    /// torch-sys's build script (which reruns when `LIBTORCH` changes) stays cached.
    pub fn env(&self) -> Vec<(String, String)> {
        let mut lib_dirs = vec![self.dir.join("lib")];
        lib_dirs.extend(self.extra_lib_dirs.iter().cloned());
        let mut ld: Vec<String> = lib_dirs.iter().map(|p| p.display().to_string()).collect();
        if let Ok(existing) = std::env::var("LD_LIBRARY_PATH") {
            // `cargo run` prepends its own target and toolchain folders for xtask
            // itself; those are cargo's business, not part of the libtorch setup.
            let cargo_added = |p: &str| {
                p.contains("/target/debug")
                    || p.contains("/target/release")
                    || p.contains("/toolchains/")
            };
            for part in existing
                .split(':')
                .filter(|s| !s.is_empty() && !cargo_added(s))
            {
                if !ld.iter().any(|p| p == part) {
                    ld.push(part.to_owned());
                }
            }
        }
        vec![
            ("LIBTORCH".to_owned(), self.dir.display().to_string()),
            ("LD_LIBRARY_PATH".to_owned(), ld.join(":")),
        ]
    }
}

/// Returns a usable libtorch, installing it first if needed.
pub fn ensure(root: &Path) -> Result<Libtorch> {
    let install_root = root.join("target").join("libtorch");
    if let Some(user) = std::env::var_os("LIBTORCH").filter(|v| !v.is_empty()) {
        let dir = PathBuf::from(user);
        // An earlier `eval $(cargo xtask env)` points LIBTORCH at our own folder.
        if dir != install_root.join("torch") {
            return from_user(dir);
        }
    }
    if let Some(lt) = existing(&install_root)? {
        return Ok(lt);
    }
    install(&install_root)?;
    existing(&install_root)?.with_context(|| {
        format!(
            "libtorch was installed into {} but is not usable",
            install_root.display()
        )
    })
}

fn from_user(dir: PathBuf) -> Result<Libtorch> {
    if !dir.join("lib").is_dir() {
        bail!(
            "LIBTORCH={} has no lib/ folder; point LIBTORCH at a libtorch {TORCH_VERSION} \
             installation, or unset it to let xtask install one into target/libtorch",
            dir.display()
        );
    }
    let version = read_version(&dir).with_context(|| {
        format!(
            "could not tell the version of the libtorch at LIBTORCH={}",
            dir.display()
        )
    })?;
    check_version(&version, &dir)?;
    let mut extra = Vec::new();
    // A pip-installed torch keeps the CUDA runtime wheels beside it.
    if let Some(site) = dir.parent() {
        let cu = site.join("nvidia").join("cu13").join("lib");
        if cu.is_dir() {
            extra.push(cu);
        }
    }
    Ok(Libtorch {
        dir,
        version,
        extra_lib_dirs: extra,
    })
}

fn existing(install_root: &Path) -> Result<Option<Libtorch>> {
    let marker = install_root.join(MARKER);
    let Ok(recorded) = std::fs::read_to_string(&marker) else {
        return Ok(None);
    };
    let dir = install_root.join("torch");
    let version = read_version(&dir)?;
    if recorded.trim() != version || !version_matches(&version) {
        eprintln!(
            "xtask: {} holds libtorch {version}, but {TORCH_VERSION} is needed; reinstalling",
            install_root.display()
        );
        std::fs::remove_dir_all(install_root)
            .with_context(|| format!("could not remove {}", install_root.display()))?;
        return Ok(None);
    }
    Ok(Some(Libtorch {
        dir,
        version,
        extra_lib_dirs: vec![install_root.join("nvidia").join("cu13").join("lib")],
    }))
}

fn version_matches(version: &str) -> bool {
    // "2.15.0", "2.15.0+cu132", "2.15.0+cpu"
    version.split('+').next() == Some(TORCH_VERSION)
}

fn check_version(version: &str, dir: &Path) -> Result<()> {
    if version_matches(version) {
        Ok(())
    } else {
        bail!(
            "the libtorch at {} is version {version}, but tch 0.27 needs {TORCH_VERSION}; \
             point LIBTORCH at a {TORCH_VERSION} installation or unset it so xtask installs one",
            dir.display()
        )
    }
}

/// Reads the version of a libtorch folder: `build-version` (official zip) or
/// `version.py` (a pip-installed torch).
fn read_version(dir: &Path) -> Result<String> {
    if let Ok(s) = std::fs::read_to_string(dir.join("build-version")) {
        return Ok(s.trim().to_owned());
    }
    let py = dir.join("version.py");
    let text = std::fs::read_to_string(&py)
        .with_context(|| format!("neither build-version nor {} found", py.display()))?;
    text.lines()
        .find_map(|l| l.strip_prefix("__version__ = "))
        .map(|v| v.trim().trim_matches('\'').trim_matches('"').to_owned())
        .with_context(|| format!("no __version__ line in {}", py.display()))
}

fn python() -> String {
    std::env::var("HELMSMAN_PYTHON").unwrap_or_else(|_| "python3".to_owned())
}

fn install(install_root: &Path) -> Result<()> {
    let parent = install_root
        .parent()
        .context("install folder has no parent")?;
    std::fs::create_dir_all(parent)
        .with_context(|| format!("could not create {}", parent.display()))?;
    remove_stale_staging(parent);

    let py = python();
    match Command::new(&py).arg("--version").output() {
        Ok(o) if o.status.success() => {}
        _ => bail!(
            "libtorch is not installed yet and `{py}` was not found; install python3 \
             (e.g. `apt-get install python3 python3-pip`), or set LIBTORCH to an existing \
             libtorch {TORCH_VERSION}"
        ),
    }
    match Command::new(&py).args(["-m", "pip", "--version"]).output() {
        Ok(o) if o.status.success() => {}
        _ => bail!(
            "`{py} -m pip` is not available; install pip (`{py} -m ensurepip --upgrade` or \
             `apt-get install python3-pip`), or set LIBTORCH to an existing libtorch {TORCH_VERSION}"
        ),
    }

    check_free_space(parent)?;

    let staging = parent.join(format!("libtorch.partial-{}", std::process::id()));
    if staging.exists() {
        std::fs::remove_dir_all(&staging).ok();
    }
    // pip's download and unpack scratch goes beside the staging folder, on the
    // disk that was just checked, and is removed with it.
    let scratch = parent.join(format!("libtorch.scratch-{}", std::process::id()));
    std::fs::create_dir_all(&scratch)
        .with_context(|| format!("could not create {}", scratch.display()))?;
    eprintln!(
        "xtask: installing libtorch {TORCH_VERSION} (CPU, about 1.3 GB) into {} — first run only",
        install_root.display()
    );
    let status = Command::new(&py)
        .args([
            "-m",
            "pip",
            "install",
            "--no-deps",
            "--no-input",
            "--disable-pip-version-check",
            "--no-warn-script-location",
            "--no-cache-dir",
            "--progress-bar",
            "on",
            "--target",
        ])
        .arg(&staging)
        .arg(format!("torch=={TORCH_VERSION}"))
        .args(EXTRA_WHEELS)
        .env("PIP_ROOT_USER_ACTION", "ignore")
        .env("TMPDIR", &scratch)
        .status();
    std::fs::remove_dir_all(&scratch).ok();
    let ok = matches!(&status, Ok(s) if s.success());
    if !ok {
        std::fs::remove_dir_all(&staging).ok();
        bail!(
            "pip could not install torch=={TORCH_VERSION} (see its output above). Check that \
             the Python package index can be reached (a proxy may need PIP_INDEX_URL or \
             HTTPS_PROXY) and that {} has about {NEEDED_GIB} GiB free, or download libtorch \
             {TORCH_VERSION} yourself and set LIBTORCH to it",
            parent.display()
        );
    }
    let finish = || -> Result<()> {
        let version = read_version(&staging.join("torch"))?;
        check_version(&version, &staging)?;
        for lib in ["libtorch_cpu.so", "libc10.so"] {
            let p = staging.join("torch").join("lib").join(lib);
            if !p.is_file() {
                bail!("the installed torch lacks {}", p.display());
            }
        }
        std::fs::write(staging.join(MARKER), format!("{version}\n"))?;
        if install_root.exists() {
            std::fs::remove_dir_all(install_root)?;
        }
        std::fs::rename(&staging, install_root).with_context(|| {
            format!(
                "could not move {} to {}",
                staging.display(),
                install_root.display()
            )
        })?;
        eprintln!("xtask: libtorch {version} installed");
        Ok(())
    };
    let res = finish();
    if res.is_err() {
        std::fs::remove_dir_all(&staging).ok();
    }
    res
}

/// Disk space an install needs at its peak: the 0.54 GB wheel being unpacked
/// plus the 1.3 GB it unpacks to, with some room to spare.
const NEEDED_GIB: f64 = 2.5;

/// Free space on the file system holding `dir`, in bytes, as `df` reports it;
/// `None` where `df` is missing or prints something unexpected.
fn free_bytes(dir: &Path) -> Option<u64> {
    let out = Command::new("df").arg("-Pk").arg(dir).output().ok()?;
    if !out.status.success() {
        return None;
    }
    parse_df_available_kib(&String::from_utf8_lossy(&out.stdout)).map(|k| k * 1024)
}

/// The "Available" column (KiB) of the data line of `df -Pk DIR`.
fn parse_df_available_kib(text: &str) -> Option<u64> {
    let line = text.lines().nth(1)?;
    line.split_whitespace().nth(3)?.parse().ok()
}

/// Refuses to start an install that would run the disk full half way.
fn check_free_space(dir: &Path) -> Result<()> {
    let Some(free) = free_bytes(dir) else {
        return Ok(());
    };
    let free_gib = free as f64 / (1u64 << 30) as f64;
    if free_gib < NEEDED_GIB {
        bail!(
            "installing libtorch needs about {NEEDED_GIB} GiB free in {}, but only {free_gib:.2} GiB \
             is; free some space (old build folders are the usual culprit) or set LIBTORCH to an \
             existing libtorch {TORCH_VERSION}",
            dir.display()
        );
    }
    Ok(())
}

/// Removes staging folders of installs whose process is gone (killed mid-install).
fn remove_stale_staging(parent: &Path) {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = name.to_str().and_then(|n| {
            n.strip_prefix("libtorch.partial-")
                .or_else(|| n.strip_prefix("libtorch.scratch-"))
        }) else {
            continue;
        };
        let alive = Path::new("/proc").join(pid).exists();
        if !alive {
            eprintln!(
                "xtask: removing an interrupted install, {}",
                e.path().display()
            );
            std::fs::remove_dir_all(e.path()).ok();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::parse_df_available_kib;

    #[test]
    fn df_available_column_is_read_from_the_data_line() {
        let text = "Filesystem     1024-blocks      Used Available Capacity Mounted on\n\
                    /dev/vda         263174212  95420144    831488     100% /\n";
        assert_eq!(parse_df_available_kib(text), Some(831_488));
        assert_eq!(parse_df_available_kib("Filesystem only\n"), None);
        assert_eq!(parse_df_available_kib("h\n/dev/x 1 2 n/a 3% /\n"), None);
    }
}
