//! `cargo xtask test-slurm`: the Slurm executor against a real Slurm.
//!
//! Needs root (else the test is skipped, saying so); installs Debian's `slurm-wlm` and
//! `munge` with apt-get when absent (skipped, saying so, where that cannot be done), starts a private single-node cluster (`munged`,
//! `slurmctld`, `slurmd` on 127.0.0.1, generated `slurm.conf`, every file in one
//! temporary folder), and checks on the `--quick` straight-line study:
//!
//! 1. `helmsman study submit` runs the study (tuning array, training array, report);
//!    one training task is requeued (`scontrol requeue`) and its attempt killed while
//!    its run is half done, and its second attempt resumes from the checkpoint;
//! 2. every file of the results equals, byte for byte, a local
//!    `helmsman experiment straight-line --quick` into the same folder;
//! 3. with one run removed, the report job refuses, naming it, and leaves the report
//!    as it was; submitting again submits only that run and the report, and the
//!    results equal the local run's again;
//! 4. submitting the finished study again finds nothing to do.
//!
//! The daemons are stopped by their process ids at the end, also on failure (their
//! jobs cancelled first).

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

/// The study the test runs.
const STUDY: &str = "straight-line";
/// Results folder of `--quick` (the study's name with `-quick`).
const QUICK: &str = "straight-line-quick";
/// Longest wait for the submitted study (it takes well under a minute).
const STUDY_TIMEOUT: Duration = Duration::from_secs(300);

/// Runs the test; a skip (no Slurm and no way to install it) is a success, said so.
pub fn test(root: &Path) -> Result<ExitCode> {
    if let Err(why) = ensure_installed() {
        eprintln!("xtask: test-slurm skipped: {why}");
        return Ok(ExitCode::SUCCESS);
    }
    let helmsman = build_helmsman(root)?;
    let mut vars = Vars(crate::libtorch::ensure(root)?.env());
    let tmp = temp_folder()?;
    let started = Instant::now();
    let result = (|| {
        let cluster = Cluster::start(&tmp, &mut vars)?;
        let r = check_study(root, &helmsman, &tmp, &vars);
        cluster.stop();
        r
    })();
    match result {
        Ok(()) => {
            let _ = std::fs::remove_dir_all(&tmp);
            eprintln!(
                "xtask: test-slurm passed ({:.0} s with the cluster up)",
                started.elapsed().as_secs_f64()
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            eprintln!(
                "xtask: test-slurm failed; its files are kept in {}",
                tmp.display()
            );
            Err(e)
        }
    }
}

/// Slurm and munge are there, or installed now; `Err` says why they cannot be.
fn ensure_installed() -> std::result::Result<(), String> {
    const TOOLS: [&str; 8] = [
        "sbatch",
        "squeue",
        "scontrol",
        "scancel",
        "sinfo",
        "slurmctld",
        "slurmd",
        "munged",
    ];
    let missing = || -> Vec<&str> { TOOLS.into_iter().filter(|t| which(t).is_none()).collect() };
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    if !root {
        return Err(
            "it needs root (the private cluster's slurmd starts the jobs as root, and \
             installing slurm-wlm and munge needs apt-get)"
                .into(),
        );
    }
    if missing().is_empty() {
        return Ok(());
    }
    if which("apt-get").is_none() {
        return Err(format!(
            "{} not installed, and installing slurm-wlm and munge needs apt-get",
            missing().join(", ")
        ));
    }
    eprintln!("xtask: installing slurm-wlm and munge (apt-get)");
    let install = || {
        Command::new("apt-get")
            .args([
                "install",
                "-y",
                "--no-install-recommends",
                "slurm-wlm",
                "munge",
            ])
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .is_ok_and(|s| s.success())
    };
    if !install() {
        let _ = Command::new("apt-get").arg("update").status();
        if !install() {
            return Err("apt-get install slurm-wlm munge failed".into());
        }
    }
    match missing().as_slice() {
        [] => Ok(()),
        m => Err(format!("{} still missing after installing", m.join(", "))),
    }
}

/// A program on `PATH` (or in the system folders daemons live in).
fn which(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin", "/sbin"].map(PathBuf::from))
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// Builds the `helmsman` binary (dev profile, as the test suite) and returns its path.
fn build_helmsman(root: &Path) -> Result<PathBuf> {
    let lt = crate::libtorch::ensure(root)?;
    let mut c = crate::cargo(root, &lt);
    c.args(["build", "-p", "helmsman-experiments", "--bin", "helmsman"]);
    if crate::status(c)? != ExitCode::SUCCESS {
        bail!("building the helmsman binary failed");
    }
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
    let bin = target.join("debug").join("helmsman");
    if !bin.is_file() {
        bail!("built helmsman, but {} is not there", bin.display());
    }
    Ok(bin)
}

/// Variables every command of the test gets: libtorch's (the tasks find it through the
/// environment `sbatch` hands on), then `SLURM_CONF`.
#[derive(Debug, Clone, Default)]
struct Vars(Vec<(String, String)>);

impl Vars {
    /// A command with the variables set.
    fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = Command::new(program);
        for (k, v) in &self.0 {
            c.env(k, v);
        }
        c
    }
}

/// A fresh world-searchable temporary folder (munged refuses a socket below a folder
/// others cannot search).
fn temp_folder() -> Result<PathBuf> {
    use std::os::unix::fs::PermissionsExt;
    let base = std::env::temp_dir();
    for n in 0..1000u32 {
        let dir = base.join(format!("helmsman-slurm-{}-{n}", std::process::id()));
        if std::fs::create_dir(&dir).is_ok() {
            std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755))?;
            return Ok(dir);
        }
    }
    bail!("could not create a temporary folder in {}", base.display())
}

/// The daemons of a private single-node cluster.
struct Cluster {
    daemons: Vec<(&'static str, Child)>,
    vars: Vars,
}

impl Cluster {
    /// Writes the key and `slurm.conf` into `dir`, starts munged, slurmctld and slurmd,
    /// and waits until the node is idle.
    fn start(dir: &Path, vars: &mut Vars) -> Result<Self> {
        for sub in ["state", "spool", "log"] {
            std::fs::create_dir_all(dir.join(sub))?;
        }
        write_key(&dir.join("munge.key"))?;
        let conf = dir.join("slurm.conf");
        std::fs::write(&conf, slurm_conf(dir)?)?;
        vars.0
            .push(("SLURM_CONF".into(), conf.display().to_string()));
        let command = |p: PathBuf| vars.command(p);
        let mut cluster = Self {
            daemons: Vec::new(),
            vars: vars.clone(),
        };
        let log = |name: &str| -> Result<Stdio> {
            Ok(std::fs::File::create(dir.join("log").join(format!("{name}.out")))?.into())
        };
        let d = |p: &str| dir.join(p).display().to_string();
        let munged = command(which("munged").context("munged")?)
            .args([
                "-F",
                "-f",
                &format!("--socket={}", d("munge.sock")),
                &format!("--key-file={}", d("munge.key")),
                &format!("--pid-file={}", d("munged.pid")),
                &format!("--log-file={}", d("log/munged.log")),
                &format!("--seed-file={}", d("munged.seed")),
            ])
            .stdout(log("munged")?)
            .stderr(log("munged-err")?)
            .spawn()
            .context("could not start munged")?;
        cluster.daemons.push(("munged", munged));
        wait_for(Duration::from_secs(10), "munged's socket", || {
            Ok(dir.join("munge.sock").exists())
        })
        .inspect_err(|_| cluster.stop_ref())?;
        let conf_s = conf.display().to_string();
        for (name, extra) in [("slurmctld", vec![]), ("slurmd", vec!["-N", "localhost"])] {
            let child = command(which(name).context(name)?)
                .args(["-D", "-f", &conf_s])
                .args(extra)
                .stdout(log(name)?)
                .stderr(log(&format!("{name}-err"))?)
                .spawn()
                .with_context(|| format!("could not start {name}"));
            match child {
                Ok(c) => cluster.daemons.push((name, c)),
                Err(e) => {
                    cluster.stop_ref();
                    return Err(e);
                }
            }
        }
        let idle = wait_for(Duration::from_secs(60), "the node to be idle", || {
            Ok(output(vars.command("sinfo").args(["-h", "-o", "%T"]))
                .is_ok_and(|s| s.trim() == "idle"))
        });
        if let Err(e) = idle {
            cluster.stop_ref();
            return Err(e.context(format!("see the logs in {}", dir.join("log").display())));
        }
        eprintln!("xtask: single-node Slurm up ({})", conf.display());
        Ok(cluster)
    }

    /// Cancels every job of this private cluster, then stops the daemons by their pids.
    fn stop(mut self) {
        self.stop_ref();
    }

    fn stop_ref(&mut self) {
        if self.daemons.iter().any(|(n, _)| *n == "slurmctld") {
            let v = &self.vars;
            let ids = output(v.command("squeue").args(["-h", "-o", "%A"])).unwrap_or_default();
            let ids: Vec<&str> = ids.split_whitespace().collect();
            if !ids.is_empty() {
                let _ = v.command("scancel").args(&ids).status();
                let _ = wait_for(Duration::from_secs(20), "the jobs to end", || {
                    Ok(
                        output(v.command("squeue").args(["-h", "-t", "running,completing"]))
                            .is_ok_and(|s| s.trim().is_empty()),
                    )
                });
            }
        }
        // slurmd, slurmctld, then munged: the reverse of the start.
        while let Some((name, mut child)) = self.daemons.pop() {
            let pid = child.id().to_string();
            let _ = Command::new("kill").args(["-TERM", &pid]).status();
            let deadline = Instant::now() + Duration::from_secs(10);
            while Instant::now() < deadline && matches!(child.try_wait(), Ok(None)) {
                std::thread::sleep(Duration::from_millis(100));
            }
            if matches!(child.try_wait(), Ok(None)) {
                let _ = child.kill();
            }
            let _ = child.wait();
            eprintln!("xtask: stopped {name} (pid {pid})");
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        self.stop_ref();
    }
}

/// A 1024-byte random munge key, readable by its owner only.
fn write_key(path: &Path) -> Result<()> {
    use std::io::Read;
    use std::os::unix::fs::PermissionsExt;
    let mut key = vec![0u8; 1024];
    std::fs::File::open("/dev/urandom")?.read_exact(&mut key)?;
    std::fs::write(path, &key)?;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o400))?;
    Ok(())
}

/// The cluster's `slurm.conf`: the node as `slurmd -C` sees it, private ports, no
/// cgroups, no accounting, fast scheduling and requeues.
fn slurm_conf(dir: &Path) -> Result<String> {
    let detected = output(Command::new(which("slurmd").context("slurmd")?).arg("-C"))?;
    let field = |k: &str| -> Option<u64> {
        detected
            .split_whitespace()
            .find_map(|w| w.strip_prefix(&format!("{k}=")))
            .and_then(|v| v.parse().ok())
    };
    let cpus = field("CPUs").context("slurmd -C printed no CPUs")?;
    let sockets = field("SocketsPerBoard").unwrap_or(1);
    let cores = field("CoresPerSocket").unwrap_or(cpus);
    let threads = field("ThreadsPerCore").unwrap_or(1);
    let memory = field("RealMemory").unwrap_or(1024).min(16_384);
    let port = 20_000 + (std::process::id() % 10_000) * 2;
    let d = |p: &str| dir.join(p).display().to_string();
    Ok(format!(
        "ClusterName=helmsmantest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort={port}
SlurmdPort={}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={},cred_expire=5
SlurmUser=root
SlurmdUser=root
StateSaveLocation={}
SlurmdSpoolDir={}
SlurmctldPidFile={}
SlurmdPidFile={}
SlurmctldLogFile={}
SlurmdLogFile={}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerParameters=sched_interval=2,bf_interval=2
ReturnToService=2
MinJobAge=3600
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 CPUs={cpus} Boards=1 SocketsPerBoard={sockets} CoresPerSocket={cores} ThreadsPerCore={threads} RealMemory={memory} State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
",
        port + 1,
        d("munge.sock"),
        d("state"),
        d("spool"),
        d("slurmctld.pid"),
        d("slurmd.pid"),
        d("log/slurmctld.log"),
        d("log/slurmd.log"),
    ))
}

/// A command's standard output, or its failure with its standard error.
fn output(c: &mut Command) -> Result<String> {
    let o = c
        .output()
        .with_context(|| format!("could not run {:?}", c.get_program()))?;
    if !o.status.success() {
        bail!(
            "{:?} failed: {}",
            c.get_program(),
            String::from_utf8_lossy(&o.stderr).trim()
        );
    }
    Ok(String::from_utf8_lossy(&o.stdout).into_owned())
}

/// Polls `ready` every 100 ms until it holds or `limit` passed.
fn wait_for(limit: Duration, what: &str, mut ready: impl FnMut() -> Result<bool>) -> Result<()> {
    let deadline = Instant::now() + limit;
    while Instant::now() < deadline {
        if ready()? {
            return Ok(());
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    bail!("timed out after {} s waiting for {what}", limit.as_secs())
}

/// The checks of the module's documentation, in order.
fn check_study(root: &Path, helmsman: &Path, tmp: &Path, vars: &Vars) -> Result<()> {
    let results = tmp.join("results");
    let out = results.join(QUICK);
    let run = |args: &[&str]| -> Result<String> {
        let mut c = vars.command(helmsman);
        c.current_dir(root).args(args);
        output(&mut c)
    };
    let out_s = out.display().to_string();
    let submit = |extra: &[&str]| -> Result<String> {
        let mut a = vec!["study", "submit", STUDY, "--quick", "--out", &out_s];
        a.extend_from_slice(extra);
        run(&a)
    };

    // The reference: a local run into the very folder the cluster will write.
    let started = Instant::now();
    run(&["experiment", STUDY, "--quick", "--out", &out_s])?;
    let local_s = started.elapsed().as_secs_f64();
    let local = tmp.join("local");
    std::fs::rename(&out, &local)?;
    eprintln!("xtask: local run of {QUICK}: {local_s:.1} s");
    let list = job_list(helmsman, root, vars, &out)?;

    // 1. The study through the executor, one training task requeued mid-run.
    let started = Instant::now();
    let submitted = submit(&[])?;
    eprint!("{submitted}");
    let ids = submitted_ids(&out)?;
    let stages: Vec<&str> = ids.iter().map(|(s, _)| s.as_str()).collect();
    if stages != ["tune", "train", "report"] {
        bail!("expected a tuning array, a training array and a report job, submitted {stages:?}");
    }
    let train = ids[1].1.clone();
    let requeued = requeue_mid_run(&list, &train, vars)?;
    wait_done(vars, &ids)?;
    let cluster_s = started.elapsed().as_secs_f64();
    let task_log = read_logs(&out, &format!("train-{train}_{requeued}"))?;
    let second = task_log
        .find("attempt 2: resuming from its checkpoint")
        .map(|at| &task_log[at..]);
    // The second attempt trained on from the first's checkpoint: generations remained.
    if !second.is_some_and(|t| t.contains("after generation")) {
        bail!("the requeued task {train}_{requeued} did not resume mid-run:\n{task_log}");
    }
    eprintln!(
        "xtask: the study ran on Slurm in {cluster_s:.1} s (task {train}_{requeued} requeued mid-run and resumed)"
    );

    // 2. Byte for byte the local run.
    same_as(&local, &out)?;
    eprintln!("xtask: the cluster's results equal the local run's, byte for byte");

    // 3. A run lost: the report job refuses, naming it; submitting again runs only it.
    let lost = list
        .iter()
        .rfind(|j| j.kind == "train")
        .context("no training job")?;
    std::fs::rename(&lost.output, tmp.join("lost-run"))?;
    let verdict = std::fs::read(out.join("verdict.md"))?;
    submit(&["--dry-run"])?;
    let report = out.join("slurm").join("report.sbatch");
    let refused = vars
        .command("sbatch")
        .current_dir(root)
        .args(["--wait", "--parsable"])
        .arg(&report)
        .output()?;
    let id = String::from_utf8_lossy(&refused.stdout).trim().to_owned();
    if refused.status.success() {
        bail!(
            "the report job {id} succeeded although run {} was missing",
            lost.name
        );
    }
    let log = read_logs(&out, &format!("report-{id}.out"))?;
    let named = "cannot report, 1 of its tunings and runs are missing";
    if !(log.contains(named) && log.contains(&lost.output.display().to_string())) {
        bail!(
            "the report job's log does not name the missing run {}:\n{log}",
            lost.name
        );
    }
    if std::fs::read(out.join("verdict.md"))? != verdict {
        bail!("the refused report job changed verdict.md");
    }
    eprintln!(
        "xtask: the report job {id} refused, naming the missing run {}",
        lost.name
    );
    submit(&[])?;
    let ids = submitted_ids(&out)?;
    let want = [
        ("train", lost.index.to_string()),
        ("report", list.len().saturating_sub(1).to_string()),
    ];
    let record = std::fs::read_to_string(out.join("slurm").join("submitted.tsv"))?;
    let got: Vec<(&str, String)> = record
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Some((*f.first()?, (*f.get(2)?).to_owned()))
        })
        .collect();
    if got != want {
        bail!(
            "submitting the half-finished study submitted {got:?}, not only the lost run and the report {want:?}"
        );
    }
    wait_done(vars, &ids)?;
    same_as(&local, &out)?;
    eprintln!(
        "xtask: submitting the half-finished study ran only job {} ({}) and the report; the results equal the local run's again",
        lost.index, lost.name
    );

    // 4. Nothing left to submit.
    let again = submit(&[])?;
    if !again.contains("every job is done") {
        bail!("submitting a finished study again submitted something:\n{again}");
    }
    eprintln!("xtask: submitting the finished study again submits nothing");
    eprintln!(
        "xtask: wall time of {QUICK}: {local_s:.1} s locally, {cluster_s:.1} s on the single-node Slurm (submission to the report's end)"
    );
    Ok(())
}

/// One line of `helmsman study jobs --format tsv`.
#[derive(Debug, Clone)]
struct Job {
    index: usize,
    kind: String,
    name: String,
    /// Its first output (a run's folder).
    output: PathBuf,
}

/// The study's job list.
fn job_list(helmsman: &Path, root: &Path, vars: &Vars, out: &Path) -> Result<Vec<Job>> {
    let mut c = vars.command(helmsman);
    c.current_dir(root)
        .args(["study", "jobs", STUDY, "--quick", "--out"]);
    c.arg(out).args(["--format", "tsv"]);
    let tsv = output(&mut c)?;
    let list: Vec<Job> = tsv
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Some(Job {
                index: f.first()?.parse().ok()?,
                kind: (*f.get(1)?).to_owned(),
                name: (*f.get(2)?).to_owned(),
                output: PathBuf::from(f.get(9)?.split(';').next()?),
            })
        })
        .collect();
    if !list.iter().any(|j| j.kind == "train") {
        bail!("the study's job list has no training job:\n{tsv}");
    }
    Ok(list)
}

/// Waits until Slurm has none of the jobs queued or running, then checks that every
/// task of each ended COMPLETED.
fn wait_done(vars: &Vars, ids: &[(String, String)]) -> Result<()> {
    let all: Vec<&str> = ids.iter().map(|(_, id)| id.as_str()).collect();
    wait_for(STUDY_TIMEOUT, "the submitted study", || {
        Ok(
            output(vars.command("squeue").args(["-h", "-j", &all.join(",")]))?
                .trim()
                .is_empty(),
        )
    })?;
    for (stage, id) in ids {
        let state = output(vars.command("scontrol").args(["show", "job", id]))?;
        if !state.contains("JobState=") || !state_all_completed(&state) {
            bail!("the {stage} job {id} did not complete:\n{state}");
        }
    }
    Ok(())
}

/// Fails naming the files that differ between the local and the cluster's results.
fn same_as(local: &Path, cluster: &Path) -> Result<()> {
    let differ = compare(local, cluster)?;
    if !differ.is_empty() {
        bail!(
            "the cluster's results differ from the local run's: {}",
            differ.join(", ")
        );
    }
    Ok(())
}

/// Whether every `JobState=` of `scontrol show job` (one per array task) is COMPLETED.
fn state_all_completed(text: &str) -> bool {
    text.split_whitespace()
        .filter_map(|w| w.strip_prefix("JobState="))
        .all(|s| s == "COMPLETED")
}

/// `(stage, job id)` of the last submission.
fn submitted_ids(out: &Path) -> Result<Vec<(String, String)>> {
    let path = out.join("slurm").join("submitted.tsv");
    let text = std::fs::read_to_string(&path).with_context(|| path.display().to_string())?;
    Ok(text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let mut f = l.split('\t');
            Some((f.next()?.to_owned(), f.next()?.to_owned()))
        })
        .collect())
}

/// Every log of the study whose name contains `part`, concatenated.
fn read_logs(out: &Path, part: &str) -> Result<String> {
    let dir = out.join("slurm").join("logs");
    let mut text = String::new();
    for e in std::fs::read_dir(&dir).with_context(|| dir.display().to_string())? {
        let p = e?.path();
        if p.file_name()
            .is_some_and(|n| n.to_string_lossy().contains(part))
        {
            text.push_str(&std::fs::read_to_string(&p)?);
        }
    }
    Ok(text)
}

/// Catches a training task mid-run (a generation saved, its run not done), freezes it
/// (`SIGSTOP`) so that it cannot run on, requeues its array task (`scontrol requeue`)
/// and kills the frozen attempt outright (`SIGKILL`, as a lost node, an out-of-memory
/// kill or the end of `KillWait` would; a `SIGTERM` alone would let it finish the
/// generation it is in, which in the quick study is its last). Slurm starts the task
/// again, which must resume from the saved generation. Returns the task's index.
fn requeue_mid_run(list: &[Job], array: &str, vars: &Vars) -> Result<usize> {
    let runs: Vec<(usize, PathBuf)> = list
        .iter()
        .filter(|j| j.kind == "train")
        .map(|j| (j.index, j.output.clone()))
        .collect();
    // The generation saved, while the run is not done.
    let saved = |dir: &Path| generation(dir).filter(|_| !dir.join("done").exists());
    let mut tried: Vec<usize> = Vec::new();
    let deadline = Instant::now() + STUDY_TIMEOUT;
    while Instant::now() < deadline {
        for (index, dir) in &runs {
            if tried.contains(index) {
                continue;
            }
            let Some(seen) = saved(dir) else {
                continue;
            };
            let Some(pid) = std::fs::read_to_string(dir.join("lock"))
                .ok()
                .and_then(|t| t.trim().parse::<u32>().ok())
            else {
                continue;
            };
            tried.push(*index);
            let pid = pid.to_string();
            if !Command::new("kill")
                .args(["-STOP", &pid])
                .status()?
                .success()
            {
                continue; // ended before it could be frozen
            }
            if saved(dir) != Some(seen) {
                let _ = Command::new("kill").args(["-CONT", &pid]).status();
                continue; // it saved again or finished first: try the next run
            }
            let task = format!("{array}_{index}");
            if let Err(e) = output(vars.command("scontrol").args(["requeue", &task])) {
                let _ = Command::new("kill").args(["-CONT", &pid]).status();
                return Err(e.context(format!("requeueing {task}")));
            }
            let _ = Command::new("kill").args(["-KILL", &pid]).status();
            eprintln!(
                "xtask: requeued training task {task} and killed its attempt (pid {pid}) with generation {seen} of its run saved"
            );
            return Ok(*index);
        }
        if tried.len() == runs.len() {
            bail!("every training run finished before it could be caught mid-run");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    bail!(
        "timed out after {} s waiting for a training run to save a generation",
        STUDY_TIMEOUT.as_secs()
    )
}

/// The generation of a random-search run's saved state (`[search] generation`), if
/// the run has one.
fn generation(dir: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(dir.join("ars-state.toml")).ok()?;
    let search = &text[text.find("\n[search]")?..];
    search
        .lines()
        .find_map(|l| l.strip_prefix("generation = "))
        .and_then(|v| v.trim().parse().ok())
}

/// The files that differ between two results folders (missing on either side, or other
/// bytes), leaving out the cluster's own `slurm/` folder and the runs' lock files (a
/// process id).
fn compare(local: &Path, cluster: &Path) -> Result<Vec<String>> {
    let a = files(local, local)?;
    let b = files(cluster, cluster)?;
    let mut differ = Vec::new();
    for f in a.iter().chain(b.iter().filter(|f| !a.contains(f))) {
        let (x, y) = (std::fs::read(local.join(f)), std::fs::read(cluster.join(f)));
        match (x, y) {
            (Ok(x), Ok(y)) if x == y => {}
            _ => differ.push(f.display().to_string()),
        }
    }
    if a.iter().filter(|f| f.starts_with("runs")).count() == 0 {
        differ.push("(no run files at all)".into());
    }
    Ok(differ)
}

/// Every file below `dir`, relative to `base`, but `slurm/` and `lock` files.
fn files(dir: &Path, base: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).with_context(|| dir.display().to_string())? {
        let p = e?.path();
        let rel = p.strip_prefix(base)?.to_path_buf();
        if rel == Path::new("slurm") || p.file_name().is_some_and(|n| n == "lock") {
            continue;
        }
        if p.is_dir() {
            out.extend(files(&p, base)?);
        } else {
            out.push(rel);
        }
    }
    out.sort();
    Ok(out)
}
