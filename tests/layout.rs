//! The crates' import graphs: no circle among their modules, and the bottom layers of agents
//! import no algorithm.
//!
//! How it checks: every module file of `agents/src` and `sim/src` (found through `mod NAME;`
//! declarations from `lib.rs`) is a node; module A imports module B when A's code names a path
//! into B: a `use` tree or an inline path starting at `crate::`, `super::`, `self::` or a child
//! module's name, resolved to the longest module prefix. Comments and string literals are
//! skipped. A module naming its own ancestors or descendants (a `mod.rs` and its children) is
//! not counted: that is the module tree, not an import between concepts. The test fails on any
//! cycle of the rest, printing it, and on any module of `run/`, `nn/` or `error.rs` that imports
//! an algorithm folder or the tables above them.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path inside its crate (`["run", "train"]`).
type ModPath = Vec<String>;

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Colons,
    Punct(char),
}

/// Tokens of `src` without comments, string and char literals.
fn tokens(src: &str) -> Vec<Tok> {
    let b: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == '/' && b.get(i + 1) == Some(&'/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && b.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c == 'r' && (b.get(i + 1) == Some(&'"') || b.get(i + 1) == Some(&'#')) {
            // A raw string: r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(Tok::Ident("r".into()));
                i += 1;
                continue;
            }
            j += 1;
            'raw: while j < b.len() {
                if b[j] == '"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break 'raw;
                }
                j += 1;
            }
            i = j;
        } else if c == '"' {
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
        } else if c == '\'' {
            // A char literal ('x', '\n') or a lifetime ('a).
            if b.get(i + 1) == Some(&'\\') {
                i += 2;
                while i < b.len() && b[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if b.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
            }
        } else if c.is_alphanumeric() || c == '_' {
            let s = i;
            while i < b.len() && (b[i].is_alphanumeric() || b[i] == '_') {
                i += 1;
            }
            out.push(Tok::Ident(b[s..i].iter().collect()));
        } else if c == ':' && b.get(i + 1) == Some(&':') {
            out.push(Tok::Colons);
            i += 2;
        } else {
            if !c.is_whitespace() {
                out.push(Tok::Punct(c));
            }
            i += 1;
        }
    }
    out
}

/// Every module of the crate rooted at `lib`, with its file.
fn modules(lib: &Path) -> BTreeMap<ModPath, PathBuf> {
    let mut out = BTreeMap::new();
    let mut todo = vec![(Vec::new(), lib.to_path_buf())];
    while let Some((path, file)) = todo.pop() {
        let text = std::fs::read_to_string(&file).unwrap();
        let toks = tokens(&text);
        let dir = file.parent().unwrap().to_path_buf();
        let stem = file.file_stem().unwrap().to_string_lossy().to_string();
        let own_dir = if ["mod", "lib", "main"].contains(&stem.as_str()) {
            dir
        } else {
            dir.join(&stem)
        };
        for w in toks.windows(3) {
            if let [Tok::Ident(m), Tok::Ident(name), Tok::Punct(';')] = w
                && m == "mod"
            {
                let child = [
                    own_dir.join(format!("{name}.rs")),
                    own_dir.join(name).join("mod.rs"),
                ]
                .into_iter()
                .find(|p| p.is_file())
                .unwrap_or_else(|| panic!("{}: mod {name} has no file", file.display()));
                let mut p = path.clone();
                p.push(name.clone());
                todo.push((p, child));
            }
        }
        out.insert(path, file);
    }
    out
}

/// The leaves of the use tree starting at `toks[*i]` (after `use`), each prefixed by `prefix`.
fn use_tree(toks: &[Tok], i: &mut usize, prefix: &[String], out: &mut Vec<Vec<String>>) {
    let mut path = prefix.to_vec();
    while *i < toks.len() {
        match &toks[*i] {
            Tok::Ident(s) if s == "as" => {
                *i += 2;
                break;
            }
            Tok::Ident(s) => {
                path.push(s.clone());
                *i += 1;
            }
            Tok::Colons => *i += 1,
            Tok::Punct('{') => {
                *i += 1;
                loop {
                    use_tree(toks, i, &path, out);
                    match toks.get(*i) {
                        Some(Tok::Punct(',')) => *i += 1,
                        _ => break,
                    }
                    if toks.get(*i) == Some(&Tok::Punct('}')) {
                        break;
                    }
                }
                *i += 1; // '}'
                return;
            }
            _ => break,
        }
    }
    if path.len() > prefix.len() {
        out.push(path);
    }
}

/// The modules module `me` (whose children are `children`) names.
fn imports(me: &ModPath, file: &Path, all: &BTreeMap<ModPath, PathBuf>) -> BTreeSet<ModPath> {
    let toks = tokens(&std::fs::read_to_string(file).unwrap());
    let children: BTreeSet<&String> = all
        .keys()
        .filter(|p| p.len() == me.len() + 1 && p.starts_with(me))
        .map(|p| p.last().unwrap())
        .collect();
    let mut paths: Vec<Vec<String>> = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        if toks[i] == Tok::Ident("use".into()) {
            i += 1;
            use_tree(&toks, &mut i, &[], &mut paths);
            continue;
        }
        if let Tok::Ident(s) = &toks[i] {
            let after_colons = i > 0 && toks[i - 1] == Tok::Colons;
            if !after_colons && toks.get(i + 1) == Some(&Tok::Colons) {
                let mut p = vec![s.clone()];
                let mut j = i + 1;
                while toks.get(j) == Some(&Tok::Colons) {
                    match toks.get(j + 1) {
                        Some(Tok::Ident(n)) => p.push(n.clone()),
                        _ => break,
                    }
                    j += 2;
                }
                paths.push(p);
                i = j;
                continue;
            }
        }
        i += 1;
    }
    let mut out = BTreeSet::new();
    for p in paths {
        let (mut base, rest): (ModPath, &[String]) = match p[0].as_str() {
            "crate" => (Vec::new(), &p[1..]),
            "self" => (me.clone(), &p[1..]),
            "super" => {
                let ups = p.iter().take_while(|s| *s == "super").count();
                (me[..me.len().saturating_sub(ups)].to_vec(), &p[ups..])
            }
            s if children.contains(&s.to_string()) => (me.clone(), &p[..]),
            _ => continue,
        };
        for s in rest {
            let mut next = base.clone();
            next.push(s.clone());
            if all.contains_key(&next) {
                base = next;
            } else {
                break;
            }
        }
        let nested = base.starts_with(me) || me.starts_with(&base);
        if !nested {
            out.insert(base);
        }
    }
    out
}

fn name(p: &ModPath) -> String {
    if p.is_empty() {
        "crate".into()
    } else {
        p.join("::")
    }
}

/// A cycle of `graph`, if any (depth-first search).
fn find_cycle(graph: &BTreeMap<ModPath, BTreeSet<ModPath>>) -> Option<Vec<ModPath>> {
    fn visit(
        v: &ModPath,
        g: &BTreeMap<ModPath, BTreeSet<ModPath>>,
        state: &mut BTreeMap<ModPath, u8>,
        stack: &mut Vec<ModPath>,
    ) -> Option<Vec<ModPath>> {
        state.insert(v.clone(), 1);
        stack.push(v.clone());
        for w in g.get(v).into_iter().flatten() {
            match state.get(w).copied().unwrap_or(0) {
                0 => {
                    if let Some(c) = visit(w, g, state, stack) {
                        return Some(c);
                    }
                }
                1 => {
                    let k = stack.iter().position(|x| x == w).unwrap();
                    let mut c = stack[k..].to_vec();
                    c.push(w.clone());
                    return Some(c);
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(v.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in graph.keys() {
        if state.get(v).copied().unwrap_or(0) == 0
            && let Some(c) = visit(v, graph, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

fn graph(krate: &str) -> BTreeMap<ModPath, BTreeSet<ModPath>> {
    let lib = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(krate)
        .join("src/lib.rs");
    let all = modules(&lib);
    all.iter()
        .map(|(p, f)| (p.clone(), imports(p, f, &all)))
        .collect()
}

fn assert_acyclic(krate: &str) -> BTreeMap<ModPath, BTreeSet<ModPath>> {
    let g = graph(krate);
    assert!(g.len() > 20, "{krate}: only {} modules found", g.len());
    if let Some(c) = find_cycle(&g) {
        let c: Vec<String> = c.iter().map(name).collect();
        panic!("{krate}: import circle {}", c.join(" -> "));
    }
    g
}

#[test]
fn sim_has_no_import_circle() {
    assert_acyclic("sim");
}

#[test]
fn agents_has_no_import_circle_and_its_bottom_imports_no_algorithm() {
    let g = assert_acyclic("agents");
    let upper = [
        "algos",
        "drivers",
        "lineup",
        "bip",
        "infogail",
        "intent",
        "irl",
        "phase_ann",
        "rl",
    ];
    let bottom = |p: &ModPath| {
        matches!(
            p.first().map(String::as_str),
            Some("run") | Some("nn") | Some("error")
        )
    };
    let mut checked = 0;
    for (m, deps) in g.iter().filter(|(m, _)| bottom(m)) {
        checked += 1;
        for d in deps {
            let top = d.first().map(String::as_str).unwrap_or("");
            assert!(
                !upper.contains(&top),
                "{} imports {}: the run machinery, nn and error.rs import no algorithm",
                name(m),
                name(d)
            );
        }
    }
    assert!(checked >= 8, "only {checked} bottom modules found");
}

#[test]
fn the_checker_sees_a_circle_and_an_import() {
    // Two modules that name each other form a circle; a parent naming its child does not.
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("src");
    std::fs::create_dir_all(src.join("b")).unwrap();
    std::fs::write(
        src.join("lib.rs"),
        "mod a;\nmod b;\n// use crate::a::X; in a comment\n",
    )
    .unwrap();
    std::fs::write(
        src.join("a.rs"),
        "use crate::b::{c::Y, Z};\npub struct X;\n",
    )
    .unwrap();
    std::fs::write(
        src.join("b/mod.rs"),
        "pub mod c;\npub use c::Y;\npub struct Z;\n",
    )
    .unwrap();
    std::fs::write(
        src.join("b/c.rs"),
        "pub struct Y;\nfn f() -> crate::a::X { let _ = \"crate::b\"; super::super::a::X }\n",
    )
    .unwrap();
    let all = modules(&src.join("lib.rs"));
    assert_eq!(all.len(), 4);
    let g: BTreeMap<ModPath, BTreeSet<ModPath>> = all
        .iter()
        .map(|(p, f)| (p.clone(), imports(p, f, &all)))
        .collect();
    let m = |s: &str| s.split("::").map(String::from).collect::<ModPath>();
    assert_eq!(g[&Vec::new()], BTreeSet::new(), "comments are not imports");
    assert_eq!(g[&m("a")], [m("b"), m("b::c")].into_iter().collect());
    assert_eq!(g[&m("b")], BTreeSet::new(), "a parent naming its child");
    assert_eq!(g[&m("b::c")], [m("a")].into_iter().collect());
    let c = find_cycle(&g).expect("a -> b::c -> a");
    assert!(c.contains(&m("a")) && c.contains(&m("b::c")), "{c:?}");
}
