//! The module graph of each crate, read from its sources: which top-level module names
//! which (`crate::m` paths and `use crate::{m, …}` groups, outside comments and test
//! code), and the circles in it. `docs/architecture.md` promises that the flow through
//! every crate runs one way; the tests below hold every crate of the workspace to it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Top-level module → the top-level modules it names.
pub type Graph = BTreeMap<String, BTreeSet<String>>;

/// The top-level module graph of the crate whose `src/` folder is `src`. `lib.rs` and
/// `main.rs` are the crate root (their re-exports are not edges), and test code (files
/// named `tests.rs` or under a `tests/` folder, and everything from a `#[cfg(test)]`
/// line on) is not read.
///
/// # Errors
/// A source file or folder that cannot be read.
pub fn graph(src: &Path) -> std::io::Result<Graph> {
    let mut g = Graph::new();
    let mut files = Vec::new();
    collect(src, &mut files)?;
    for file in files {
        let rel = file.strip_prefix(src).unwrap_or(&file);
        let parts: Vec<String> = rel
            .iter()
            .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_owned())
            .collect();
        let Some(top) = parts.first().cloned() else {
            continue;
        };
        if matches!(top.as_str(), "lib" | "main" | "bin") || parts.iter().any(|p| p == "tests") {
            continue;
        }
        let text = std::fs::read_to_string(&file)?;
        let named = g.entry(top.clone()).or_default();
        named.extend(references(&text).into_iter().filter(|m| *m != top));
    }
    let modules: BTreeSet<String> = g.keys().cloned().collect();
    for named in g.values_mut() {
        named.retain(|m| modules.contains(m));
    }
    Ok(g)
}

fn collect(dir: &Path, out: &mut Vec<std::path::PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            collect(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    Ok(())
}

/// The top-level modules that `text` (one source file) names through `crate::`.
fn references(text: &str) -> BTreeSet<String> {
    let lines: Vec<&str> = text.lines().collect();
    // Code up to the test module (`#[cfg(test)]` above a `mod`), comments left out.
    let end = lines
        .windows(2)
        .position(|w| w[0].trim() == "#[cfg(test)]" && w[1].trim_start().starts_with("mod "))
        .unwrap_or(lines.len());
    let code: Vec<&str> = lines[..end]
        .iter()
        .copied()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect();
    let code = code.join("\n");
    let mut out = BTreeSet::new();
    let mut rest = code.as_str();
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            out.extend(
                group[..end]
                    .split(',')
                    .filter_map(|item| ident(item.trim_start()).map(str::to_owned)),
            );
        } else if let Some(m) = ident(rest) {
            out.insert(m.to_owned());
        }
    }
    out
}

/// The identifier `s` starts with.
fn ident(s: &str) -> Option<&str> {
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    (end > 0).then(|| &s[..end])
}

/// A circle of `g` (its modules in order, the first repeated at the end), if it has one.
#[must_use]
pub fn circle(g: &Graph) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        Open,
        Done,
    }
    fn visit<'a>(
        g: &'a Graph,
        m: &'a str,
        marks: &mut BTreeMap<&'a str, Mark>,
        path: &mut Vec<&'a str>,
    ) -> Option<Vec<String>> {
        match marks.get(m) {
            Some(Mark::Done) => return None,
            Some(Mark::Open) => {
                let from = path.iter().position(|p| *p == m).unwrap_or(0);
                let mut c: Vec<String> = path[from..].iter().map(|s| (*s).to_owned()).collect();
                c.push(m.to_owned());
                return Some(c);
            }
            None => {}
        }
        marks.insert(m, Mark::Open);
        path.push(m);
        for next in g.get(m).into_iter().flatten() {
            if let Some(c) = visit(g, next, marks, path) {
                return Some(c);
            }
        }
        path.pop();
        marks.insert(m, Mark::Done);
        None
    }
    let mut marks = BTreeMap::new();
    g.keys()
        .find_map(|m| visit(g, m, &mut marks, &mut Vec::new()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edges(list: &[(&str, &[&str])]) -> Graph {
        list.iter()
            .map(|(m, to)| {
                (
                    (*m).to_owned(),
                    to.iter().map(|t| (*t).to_owned()).collect(),
                )
            })
            .collect()
    }

    #[test]
    fn references_read_paths_and_use_groups_but_not_comments_or_tests() {
        let text = "use crate::error::{Error, Result};\nuse crate::{plan, run_store::RunDir};\n\
                    // crate::report is only mentioned\n#[cfg(test)]\nfn g() {}\n\
                    fn f() { crate::evaluation::run(); }\n#[cfg(test)]\nmod tests { use crate::study; }\n";
        let got: Vec<String> = references(text).into_iter().collect();
        assert_eq!(got, ["error", "evaluation", "plan", "run_store"]);
    }

    #[test]
    fn a_circle_is_found_with_its_path_and_a_one_way_graph_has_none() {
        let one_way = edges(&[("a", &["b", "c"]), ("b", &["c"]), ("c", &[])]);
        assert_eq!(circle(&one_way), None);
        let round = edges(&[("a", &["b"]), ("b", &["c"]), ("c", &["a"]), ("d", &["a"])]);
        assert_eq!(
            circle(&round).expect("circle"),
            ["a", "b", "c", "a"].map(str::to_owned)
        );
    }

    /// Every crate of the workspace: no two top-level modules name each other, directly
    /// or through others.
    #[test]
    fn no_crate_of_the_workspace_has_a_module_circle() {
        let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates");
        let mut seen = 0;
        for entry in std::fs::read_dir(&crates).expect("crates/") {
            let src = entry.expect("entry").path().join("src");
            if !src.is_dir() {
                continue;
            }
            let g = graph(&src).expect("sources read");
            seen += g.len();
            assert_eq!(circle(&g), None, "module circle in {}", src.display());
        }
        assert!(seen > 20, "the crates' modules were read ({seen})");
    }
}
