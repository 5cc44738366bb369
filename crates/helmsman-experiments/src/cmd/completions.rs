//! `helmsman completions SHELL`: a shell completion script for `helmsman`, printed to
//! standard output (e.g. `helmsman completions bash > ~/.local/share/bash-completion/completions/helmsman`).

use clap::CommandFactory as _;
use clap_complete::Shell;

/// The arguments of `helmsman completions`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "\
Install the script where the shell looks for completions, e.g.
  bash: helmsman completions bash > ~/.local/share/bash-completion/completions/helmsman
  zsh:  helmsman completions zsh > \"${fpath[1]}/_helmsman\"
  fish: helmsman completions fish > ~/.config/fish/completions/helmsman.fish")]
pub struct CompletionsArgs {
    /// The shell to write the script for.
    #[arg(value_enum)]
    pub shell: Shell,
}

/// The completion script of `shell`.
#[must_use]
pub fn script(shell: Shell) -> String {
    let mut cmd = super::Cli::command();
    let mut out = Vec::new();
    clap_complete::generate(shell, &mut cmd, "helmsman", &mut out);
    String::from_utf8_lossy(&out).into_owned()
}

/// Runs `helmsman completions`.
///
/// # Errors
/// Standard output cannot be written.
pub fn run(args: &CompletionsArgs) -> anyhow::Result<()> {
    use std::io::Write as _;
    std::io::stdout().write_all(script(args.shell).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bash_script_completes_every_subcommand() {
        let s = script(Shell::Bash);
        assert!(s.contains("_helmsman()"), "{s}");
        for sub in [
            "maneuver",
            "nomoto",
            "experiment",
            "study",
            "train",
            "evaluate",
            "tune-los",
            "verdict",
            "fidelity",
            "completions",
        ] {
            assert!(s.contains(sub), "{sub} missing");
        }
        assert!(s.contains("--current-speed") && s.contains("run-job"));
        assert!(script(Shell::Zsh).contains("#compdef helmsman"));
    }
}
