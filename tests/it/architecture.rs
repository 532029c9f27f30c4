//! ARCHITECTURE.md's rules, read from the source: the file-level import graph of `src/` has no
//! cycle, and each layer imports only the layers below it.
//!
//! An edge A → B is any path in A that names B's module: a `use` item (its braces expanded) or a
//! path written inline (`crate::…`, `super::…`, `self::…`, `$crate::…`, a child module's name),
//! resolved to the file that defines the longest prefix of the path. Comments, strings and the
//! `#[cfg(test)]` module at a file's end are not read.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path: `["model", "ar1"]` for src/model/ar1.rs, `[]` for lib.rs, `["<bin>", …]` for
/// the binary's main.rs and the modules it declares.
type Module = Vec<String>;

const BIN: &str = "<bin>";

/// What each top-level module may import besides itself. The engines may use each other as long
/// as no cycle forms (checked separately).
fn allowed(layer: &str) -> Option<&'static [&'static str]> {
    // The engines and the layers below them; a process adds the study tier and two leaves.
    const ENGINES: &[&str] = &[
        "model",
        "observe",
        "pde",
        "montecarlo",
        "waves",
        "fatigue",
        "rotor",
    ];
    const PROCESSES: &[&str] = &[
        "model",
        "observe",
        "pde",
        "montecarlo",
        "waves",
        "fatigue",
        "rotor",
        "study",
        "problem",
        "finite",
    ];
    Some(match layer {
        "model" | "observe" | "problem" | "finite" | "config" | "dashboard" => &[],
        "pde" | "montecarlo" | "waves" | "fatigue" | "rotor" | "study" => ENGINES,
        "processes" => PROCESSES,
        "jobs" => &["processes", "observe", "problem", "config", "model"],
        "http" => &[
            "jobs",
            "processes",
            "problem",
            "config",
            "dashboard",
            "observe",
            "model",
        ],
        "server" => &["http", "jobs", "config", "processes", "observe", "problem"],
        _ => return None,
    })
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The source without comments, string and character literals (each string becomes `""`).
fn code_only(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && (next == Some('"') || next == Some('#'))
            && !c[..i]
                .last()
                .is_some_and(|p| p.is_alphanumeric() || *p == '_')
        {
            // A raw string r#…#"…"#…#.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' {
            // A character literal ('x', '\n', '\''), or a lifetime ('a), kept.
            if next == Some('\\') {
                let mut j = i + 2;
                while j < c.len() && c[j] != '\'' {
                    j += 1;
                }
                i = j + 1;
                out.push_str("' '");
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
                out.push_str("' '");
            } else {
                out.push(c[i]);
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// `code` without its `#[cfg(test)] mod … { … }` blocks (other items under `#[cfg(test)]` stay
/// and count).
fn without_test_modules(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut rest = code;
    while let Some(i) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..i]);
        let after = &rest[i + "#[cfg(test)]".len()..];
        let item = after.trim_start();
        let is_module = item.starts_with("mod ") || item.starts_with("pub mod ");
        match (is_module, item.find('{'), item.find(';')) {
            (true, Some(open), semi) if semi.map_or(true, |s| s > open) => {
                let mut depth = 0;
                let mut end = item.len();
                for (k, ch) in item[open..].char_indices() {
                    match ch {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = open + k + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                rest = &item[end..];
            }
            _ => rest = after,
        }
    }
    out.push_str(rest);
    out
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Ident(String),
    Path,
    Open,
    Close,
    Comma,
    Semi,
    Other,
}

fn tokens(code: &str) -> Vec<Token> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        if ch.is_alphabetic() || ch == '_' || (ch == '$' && c.get(i + 1) == Some(&'c')) {
            let start = i;
            i += 1;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            out.push(Token::Ident(word.trim_start_matches('$').to_string()));
            continue;
        }
        out.push(match ch {
            ':' if c.get(i + 1) == Some(&':') => {
                i += 1;
                Token::Path
            }
            '{' => Token::Open,
            '}' => Token::Close,
            ',' => Token::Comma,
            ';' => Token::Semi,
            c if c.is_whitespace() => {
                i += 1;
                continue;
            }
            _ => Token::Other,
        });
        i += 1;
    }
    out
}

/// The paths of a `use` tree starting at `tokens[*at]`, up to its `;`.
fn use_tree(tokens: &[Token], at: &mut usize, prefix: &[String], out: &mut Vec<Vec<String>>) {
    let mut path = prefix.to_vec();
    while *at < tokens.len() {
        match &tokens[*at] {
            Token::Ident(w) if w == "as" => {
                *at += 2;
                break;
            }
            Token::Ident(w) => path.push(w.clone()),
            Token::Path => {}
            Token::Open => {
                *at += 1;
                loop {
                    use_tree(tokens, at, &path, out);
                    match tokens.get(*at) {
                        Some(Token::Comma) => *at += 1,
                        Some(Token::Close) => {
                            *at += 1;
                            break;
                        }
                        _ => break,
                    }
                    if tokens.get(*at) == Some(&Token::Close) {
                        *at += 1;
                        break;
                    }
                }
                return;
            }
            _ => break,
        }
        *at += 1;
    }
    out.push(path);
}

struct Graph {
    files: BTreeMap<Module, PathBuf>,
    edges: BTreeMap<Module, BTreeSet<Module>>,
}

fn module_of(src: &Path, file: &Path, bin_modules: &BTreeSet<String>) -> Module {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    if parts == ["lib"] {
        return Vec::new();
    }
    if parts == ["main"] {
        return vec![BIN.to_string()];
    }
    if bin_modules.contains(&parts[0]) {
        parts.insert(0, BIN.to_string());
    }
    parts
}

impl Graph {
    fn read(src: &Path) -> Self {
        let mut paths = Vec::new();
        rust_files(src, &mut paths);
        let main = code_only(&std::fs::read_to_string(src.join("main.rs")).unwrap());
        let main_tokens = tokens(&main);
        let bin_modules: BTreeSet<String> = main_tokens
            .windows(3)
            .filter_map(|w| match w {
                [Token::Ident(m), Token::Ident(name), Token::Semi] if m == "mod" => {
                    Some(name.clone())
                }
                _ => None,
            })
            .collect();
        let files: BTreeMap<Module, PathBuf> = paths
            .into_iter()
            .map(|p| (module_of(src, &p, &bin_modules), p))
            .collect();
        let mut edges = BTreeMap::new();
        for (module, path) in &files {
            let code = without_test_modules(&code_only(&std::fs::read_to_string(path).unwrap()));
            let t = tokens(&code);
            let mut referenced = Vec::new();
            let mut i = 0;
            while i < t.len() {
                if t[i] == Token::Ident("use".into()) {
                    i += 1;
                    use_tree(&t, &mut i, &[], &mut referenced);
                    continue;
                }
                let starts_path = matches!(&t[i], Token::Ident(_))
                    && (i == 0 || t[i - 1] != Token::Path)
                    && t.get(i + 1) == Some(&Token::Path);
                if starts_path {
                    let mut path = Vec::new();
                    let mut j = i;
                    while let Some(Token::Ident(w)) = t.get(j) {
                        path.push(w.clone());
                        if t.get(j + 1) != Some(&Token::Path) {
                            break;
                        }
                        j += 2;
                    }
                    referenced.push(path);
                    i = j + 1;
                    continue;
                }
                i += 1;
            }
            let targets: BTreeSet<Module> = referenced
                .iter()
                .filter_map(|p| resolve(&files, module, p))
                .filter(|m| m != module)
                .collect();
            edges.insert(module.clone(), targets);
        }
        Graph { files, edges }
    }

    /// The strongly connected components of more than one file (Tarjan).
    fn cycles(&self) -> Vec<Vec<Module>> {
        struct State<'a> {
            graph: &'a Graph,
            index: BTreeMap<&'a Module, usize>,
            low: BTreeMap<&'a Module, usize>,
            stack: Vec<&'a Module>,
            on_stack: BTreeSet<&'a Module>,
            found: Vec<Vec<Module>>,
        }
        fn visit<'a>(s: &mut State<'a>, v: &'a Module) {
            let n = s.index.len();
            s.index.insert(v, n);
            s.low.insert(v, n);
            s.stack.push(v);
            s.on_stack.insert(v);
            for w in &s.graph.edges[v] {
                if !s.index.contains_key(w) {
                    visit(s, w);
                    let low = s.low[v].min(s.low[w]);
                    s.low.insert(v, low);
                } else if s.on_stack.contains(w) {
                    let low = s.low[v].min(s.index[w]);
                    s.low.insert(v, low);
                }
            }
            if s.low[v] == s.index[v] {
                let mut component = Vec::new();
                while let Some(w) = s.stack.pop() {
                    s.on_stack.remove(w);
                    component.push(w.clone());
                    if w == v {
                        break;
                    }
                }
                if component.len() > 1 {
                    s.found.push(component);
                }
            }
        }
        let mut s = State {
            graph: self,
            index: BTreeMap::new(),
            low: BTreeMap::new(),
            stack: Vec::new(),
            on_stack: BTreeSet::new(),
            found: Vec::new(),
        };
        for v in self.edges.keys() {
            if !s.index.contains_key(v) {
                visit(&mut s, v);
            }
        }
        s.found
    }
}

/// The file module that `path`, written in `module`, names: the longest prefix that is a file.
fn resolve(files: &BTreeMap<Module, PathBuf>, module: &Module, path: &[String]) -> Option<Module> {
    let first = path.first()?;
    let mut full: Vec<String> = match first.as_str() {
        "crate" | "stochtower" => {
            let mut base = if module.first().is_some_and(|m| m == BIN) && first == "crate" {
                vec![BIN.to_string()]
            } else {
                Vec::new()
            };
            base.extend(path[1..].iter().cloned());
            base
        }
        "super" => {
            let mut base = module.clone();
            let mut rest = path;
            while rest.first().is_some_and(|s| s == "super") {
                base.pop();
                rest = &rest[1..];
            }
            base.extend(rest.iter().cloned());
            base
        }
        "self" => {
            let mut base = module.clone();
            base.extend(path[1..].iter().cloned());
            base
        }
        _ => {
            let mut child = module.clone();
            child.push(first.clone());
            if !files.contains_key(&child) {
                return None;
            }
            let mut base = module.clone();
            base.extend(path.iter().cloned());
            base
        }
    };
    while !full.is_empty() {
        if files.contains_key(&full) {
            return Some(full);
        }
        full.pop();
    }
    None
}

fn name(m: &Module) -> String {
    if m.is_empty() {
        "lib".into()
    } else {
        m.join("/")
    }
}

fn graph() -> Graph {
    Graph::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"))
}

#[test]
fn no_file_imports_a_module_that_imports_it_back() {
    let g = graph();
    assert!(g.files.len() > 100, "read {} files", g.files.len());
    let cycles: Vec<Vec<String>> = g
        .cycles()
        .iter()
        .map(|c| c.iter().map(name).collect())
        .collect();
    assert!(cycles.is_empty(), "import cycles: {cycles:?}");
}

#[test]
fn each_layer_imports_only_the_layers_below_it() {
    let g = graph();
    let mut violations = Vec::new();
    for (from, targets) in &g.edges {
        let Some(layer) = from.first() else { continue };
        if layer == BIN {
            continue;
        }
        let allowed = allowed(layer).unwrap_or_else(|| {
            panic!("src/{layer} has no row in the layer table: add it (and to ARCHITECTURE.md)")
        });
        for to in targets {
            let Some(target) = to.first() else {
                violations.push(format!("{} → lib", name(from)));
                continue;
            };
            if target != layer && !allowed.contains(&target.as_str()) {
                violations.push(format!("{} → {}", name(from), name(to)));
            }
        }
    }
    assert!(
        violations.is_empty(),
        "imports against the layers: {violations:#?}"
    );
}

/// The study tier is typed: no JSON values, no JSON pointers, no HTTP.
#[test]
fn the_study_tier_speaks_no_json_and_no_http() {
    let g = graph();
    let mut found = Vec::new();
    for (module, path) in &g.files {
        if module.first().map_or(true, |m| m != "study") {
            continue;
        }
        let text = std::fs::read_to_string(path).unwrap();
        let code = without_test_modules(&code_only(&text));
        for word in ["serde_json", "axum", "sqlx", "Value"] {
            if tokens(&code).contains(&Token::Ident(word.into())) {
                found.push(format!("{}: {word}", name(module)));
            }
        }
        if without_test_modules(&text).contains("\"/inputs") {
            found.push(format!("{}: a JSON pointer", name(module)));
        }
    }
    assert!(found.is_empty(), "{found:?}");
}

/// The reader itself, on a snippet whose edges are known: a use tree with braces and renames,
/// inline paths, super, and paths inside comments and strings that must not count.
#[test]
fn the_import_reader_finds_use_trees_and_inline_paths_and_nothing_in_comments() {
    let code = code_only(
        r##"use crate::a::{b::{C, D as E}, f};
        // use crate::g::H;
        /* crate::g::I */
        fn x() { let s = "crate::g::J"; let r = r#"crate::g::K"#; let c = '"'; super::m::n(); crate::p::Q::new(); }
        "##,
    );
    let stripped = without_test_modules(
        "use a::b;\n#[cfg(test)]\nmod tests { use crate::x::Y; fn f() { if true { } } }\nuse c::d;",
    );
    assert_eq!(stripped, "use a::b;\n\nuse c::d;");
    let t = tokens(&code);
    let mut uses = Vec::new();
    let mut i = 1;
    use_tree(&t, &mut i, &[], &mut uses);
    assert_eq!(
        uses,
        vec![
            vec!["crate", "a", "b", "C"],
            vec!["crate", "a", "b", "D"],
            vec!["crate", "a", "f"]
        ]
        .into_iter()
        .map(|p| p.into_iter().map(String::from).collect::<Vec<_>>())
        .collect::<Vec<_>>()
    );
    assert!(!code.contains("g::"), "{code}");
    assert!(code.contains("super::m::n") && code.contains("crate::p::Q::new"));
    let files: BTreeMap<Module, PathBuf> = [vec!["a"], vec!["a", "b"], vec!["m"], vec!["p"]]
        .into_iter()
        .map(|m| (m.into_iter().map(String::from).collect(), PathBuf::new()))
        .collect();
    let here: Module = vec!["z".into(), "y".into()];
    let path = |p: &[&str]| p.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(
        resolve(&files, &here, &path(&["crate", "a", "b", "C"])),
        Some(path(&["a", "b"]))
    );
    assert_eq!(
        resolve(&files, &here, &path(&["crate", "a", "f"])),
        Some(path(&["a"]))
    );
    assert_eq!(resolve(&files, &here, &path(&["super", "m"])), None);
    assert_eq!(
        resolve(&files, &path(&["z"]), &path(&["super", "m", "n"])),
        Some(path(&["m"]))
    );
}

/// A path `literal` written in `file`, resolved lexically: against the file's folder where the
/// line includes a file at compile time (`include_str!`, `include_bytes!`, `#[path]`), else
/// against the repository's root (a runtime path, or `concat!(env!("CARGO_MANIFEST_DIR"), …)`).
/// Whether it leaves `root`.
fn leaves(root: &Path, file: &Path, line: &str, literal: &str) -> bool {
    let compile_time = ["include_str!", "include_bytes!", "#[path"]
        .iter()
        .any(|m| line.contains(m));
    let base = if compile_time {
        file.parent().unwrap().to_path_buf()
    } else {
        root.to_path_buf()
    };
    let mut parts: Vec<std::ffi::OsString> = Vec::new();
    for c in base.join(literal.trim_start_matches('/')).components() {
        match c {
            std::path::Component::ParentDir => {
                parts.pop();
            }
            std::path::Component::CurDir => {}
            other => parts.push(other.as_os_str().to_owned()),
        }
    }
    !parts.iter().collect::<PathBuf>().starts_with(root)
}

/// The string literals of a line (no escapes inside: paths need none).
fn literals(line: &str) -> Vec<&str> {
    line.split('"').skip(1).step_by(2).collect()
}

/// A user's clone has nothing beside it: no test, bench or source file reads a path that leaves
/// the repository. Each string literal with a `..` in it is resolved as a path (see [`leaves`]).
#[test]
fn nothing_reads_a_path_outside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["src", "tests", "benches"] {
        rust_files(&root.join(dir), &mut files);
    }
    let mut outside = Vec::new();
    // This file's own examples of paths that leave are not reads.
    for file in files
        .iter()
        .filter(|f| !f.ends_with("tests/it/architecture.rs"))
    {
        let text = std::fs::read_to_string(file).unwrap();
        for (n, line) in text.lines().enumerate() {
            if literals(line)
                .iter()
                .any(|l| l.contains("..") && l.contains('/') && leaves(root, file, line, l))
            {
                outside.push(format!("{}:{}: {}", file.display(), n + 1, line.trim()));
            }
        }
    }
    assert!(
        outside.is_empty(),
        "paths outside the repository: {outside:#?}"
    );
    // The resolver itself.
    let here = root.join("src/model/presets.rs");
    assert!(!leaves(
        root,
        &here,
        "include_str!(",
        "../../presets/x.json"
    ));
    assert!(leaves(
        root,
        &here,
        "include_str!(",
        "../../../elsewhere/x.json"
    ));
    assert!(leaves(root, &here, "concat!(", "/../elsewhere/data/x.json"));
    assert!(!leaves(root, &here, "read(", "tests/data/x.json"));
}
