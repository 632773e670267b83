//! Every relative link in README.md, ARCHITECTURE.md, CHANGELOG.md, docs/ and reports/ names a
//! file or folder of the repository, so moving a page or a config cannot leave a dangling link.

use std::path::{Path, PathBuf};

fn markdown(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            markdown(&p, out);
        } else if p.extension().is_some_and(|x| x == "md") {
            out.push(p);
        }
    }
}

/// The targets of `[text](target)` links in `text`.
fn links(text: &str) -> Vec<String> {
    let mut v = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(j) = rest.find(')') {
            let t = &rest[..j];
            if !t.contains(char::is_whitespace) {
                v.push(t.to_string());
            }
        }
    }
    v
}

#[test]
fn every_relative_link_in_the_docs_resolves() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = ["README.md", "ARCHITECTURE.md", "CHANGELOG.md"]
        .iter()
        .map(|f| root.join(f))
        .collect();
    markdown(&root.join("docs"), &mut files);
    markdown(&root.join("reports"), &mut files);
    let (mut checked, mut missing) = (0, Vec::new());
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for t in links(&text) {
            if t.starts_with("http") || t.starts_with('#') || t.starts_with("mailto:") {
                continue;
            }
            let path = t.split('#').next().unwrap();
            checked += 1;
            if !f.parent().unwrap().join(path).exists() {
                missing.push(format!("{}: {t}", f.display()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "dangling links:\n{}",
        missing.join("\n")
    );
    assert!(checked > 50, "only {checked} links checked");
    assert!(links("see [a](b.md) and [c](d e)") == vec!["b.md".to_string()]);
}
