//! One message from an error and its causes, each said once.
//!
//! Errors of the workspace's crates name their cause in their own message and also
//! return it from `source()`, so that both a caller that prints one error and one that
//! walks the chain see the cause. Walking the chain and joining every message would say
//! a cause two or three times; [`describe`] joins them and leaves out what the message
//! before already said.

use std::error::Error;

/// `err`'s message and those of its causes, joined by `": "`, leaving out a cause whose
/// message the previous one already contains, and a path the previous message ends with
/// at the start of the next (`environment config a.toml` + `a.toml: invalid …`).
#[must_use]
pub fn describe(err: &(dyn Error + 'static)) -> String {
    let mut out = err.to_string();
    let mut previous = out.clone();
    let mut cause = err.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !previous.contains(&text) {
            let tail = previous.rsplit(' ').next().unwrap_or_default();
            let rest = (!tail.is_empty())
                .then(|| text.strip_prefix(tail).and_then(|t| t.strip_prefix(": ")))
                .flatten()
                .unwrap_or(&text);
            out.push_str(": ");
            out.push_str(rest);
        }
        previous = text;
        cause = c.source();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_config_error_names_its_file_and_its_cause_once() {
        let dir = std::env::temp_dir().join(format!("helmsman-chain-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let file = dir.join("env.toml");
        std::fs::write(&file, "max_steps = 0\n").expect("write");
        let err = crate::spec::load_env(&file).expect_err("max_steps = 0 is refused");
        let text = describe(&err);
        assert_eq!(text.matches("max_steps = 0").count(), 1, "{text}");
        assert_eq!(text.matches("env.toml").count(), 1, "{text}");
        assert!(text.contains("1 to 1 000 000"), "{text}");
        // the plain walk repeats the cause
        let mut walked = Vec::new();
        let mut c: Option<&(dyn Error + 'static)> = Some(&err);
        while let Some(e) = c {
            walked.push(e.to_string());
            c = e.source();
        }
        assert!(walked.join(": ").matches("max_steps = 0").count() > 1);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn causes_that_add_something_are_kept() {
        let inner = std::io::Error::other("disk full");
        let outer = crate::error::Error::Write {
            path: "a/b.csv".into(),
            source: inner,
        };
        assert_eq!(describe(&outer), "could not write a/b.csv: disk full");
    }
}
