//! The crate's structure: no source file over [`MAX_LINES`] lines and no import cycles
//! between the files under `src/`.
//!
//! Only std is used. The checks work on an in-memory map "path relative to `src/`" → text,
//! so the unit tests at the bottom feed them synthetic trees.
//!
//! How the import graph is built: every file (except the binary `main.rs` and test files
//! named `tests.rs`) is lexed with comments, string and char literals removed. Every path it
//! names, in `use` trees (nested braces, `self`, globs, `as`) and inline in code
//! (`crate::a::B::new()`, `super::x::f()`), that starts with `crate`, `super`, `self` or the
//! name of a child module the file declares, is made absolute and resolved to the file that
//! defines the deepest module it names. `mod x;` declarations are not edges, a `use x::Item`
//! of a child is. Items under `#[cfg(test)]` are skipped; inline `mod m { .. }` blocks are
//! followed so `super` inside them means what it means to rustc.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

/// The longest a file under `src/` may be.
const MAX_LINES: usize = 700;

/// Path relative to `src/` (with `/` separators) → file text.
type Files = BTreeMap<String, String>;

/// Why a file depends on another: the first reference found.
#[derive(Debug, Clone, PartialEq)]
struct Evidence {
    line: usize,
    path: String,
}

/// file → file it refers to → first reference.
type Graph = BTreeMap<String, BTreeMap<String, Evidence>>;

// ---------------------------------------------------------------------------------------------
// Reading the tree
// ---------------------------------------------------------------------------------------------

fn src_files() -> Files {
    fn walk(root: &Path, dir: &Path, out: &mut Files) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(root, &p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(root).unwrap();
                let key = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect::<Vec<_>>()
                    .join("/");
                let text = std::fs::read_to_string(&p)
                    .unwrap_or_else(|e| panic!("reading {}: {e}", p.display()));
                out.insert(key, text);
            }
        }
    }
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Files::new();
    walk(&src, &src, &mut out);
    assert!(
        out.contains_key("lib.rs"),
        "no src/lib.rs under {}",
        src.display()
    );
    out
}

// ---------------------------------------------------------------------------------------------
// Line limit
// ---------------------------------------------------------------------------------------------

/// Files over `limit` lines, with their line counts, longest first.
fn oversized(files: &Files, limit: usize) -> Vec<(String, usize)> {
    let mut v: Vec<(String, usize)> = files
        .iter()
        .map(|(k, t)| (k.clone(), t.lines().count()))
        .filter(|(_, n)| *n > limit)
        .collect();
    v.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    v
}

fn check_line_limit(files: &Files, limit: usize) -> Result<(), String> {
    let over = oversized(files, limit);
    if over.is_empty() {
        return Ok(());
    }
    let mut m = format!(
        "{} file(s) under src/ are over {limit} lines:\n",
        over.len()
    );
    for (f, n) in &over {
        writeln!(m, "    src/{f}: {n} lines").unwrap();
    }
    Err(m)
}

// ---------------------------------------------------------------------------------------------
// Lexer: identifiers, `::`, punctuation; comments and literals dropped
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    /// `::`
    Sep,
    Punct(char),
    /// A string, char or number literal (its text is dropped).
    Lit,
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    line: usize,
}

fn is_ident_start(c: char) -> bool {
    c == '_' || c.is_alphabetic()
}

fn is_ident_continue(c: char) -> bool {
    c == '_' || c.is_alphanumeric()
}

fn lex(text: &str) -> Vec<Token> {
    let c: Vec<char> = text.chars().collect();
    let at = |i: usize| c.get(i).copied().unwrap_or('\0');
    let mut out = Vec::new();
    let mut line = 1;
    let mut i = 0;
    // Skips a quoted string body starting just after the opening `"`; returns the index after
    // the closing quote. `hashes` is `Some(n)` for a raw string closed by `"` + n `#`.
    let skip_string = |mut i: usize, hashes: Option<usize>, line: &mut usize| -> usize {
        while i < c.len() {
            match c[i] {
                '\n' => *line += 1,
                '\\' if hashes.is_none() => {
                    if at(i + 1) == '\n' {
                        *line += 1;
                    }
                    i += 1;
                }
                '"' => match hashes {
                    None => return i + 1,
                    Some(n) if (1..=n).all(|k| at(i + k) == '#') => return i + 1 + n,
                    Some(_) => {}
                },
                _ => {}
            }
            i += 1;
        }
        i
    };
    while i < c.len() {
        let ch = c[i];
        let start_line = line;
        let push = |out: &mut Vec<Token>, tok| {
            out.push(Token {
                tok,
                line: start_line,
            })
        };
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            let mut depth = 0usize;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if c[i] == '\n' {
                        line += 1;
                    }
                    i += 1;
                }
            }
        } else if ch == '"' {
            i = skip_string(i + 1, None, &mut line);
            push(&mut out, Tok::Lit);
        } else if ch == '\'' {
            if at(i + 1) == '\\' {
                // escaped char literal: '\n', '\'', '\u{..}'
                i += 3;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
                push(&mut out, Tok::Lit);
            } else if at(i + 2) == '\'' {
                i += 3;
                push(&mut out, Tok::Lit);
            } else {
                // lifetime or label: drop the quote, the name lexes as an identifier
                i += 1;
            }
        } else if ch.is_ascii_digit() {
            while i < c.len() && is_ident_continue(c[i]) {
                i += 1;
            }
            push(&mut out, Tok::Lit);
        } else if is_ident_start(ch) {
            let s = i;
            while i < c.len() && is_ident_continue(c[i]) {
                i += 1;
            }
            let w: String = c[s..i].iter().collect();
            let raw_prefix = matches!(w.as_str(), "r" | "br" | "cr");
            if at(i) == '"' && matches!(w.as_str(), "r" | "br" | "cr" | "b" | "c") {
                let hashes = raw_prefix.then_some(0);
                i = skip_string(i + 1, hashes, &mut line);
                push(&mut out, Tok::Lit);
            } else if at(i) == '#' && raw_prefix && {
                let mut j = i;
                while at(j) == '#' {
                    j += 1;
                }
                at(j) == '"'
            } {
                let mut n = 0;
                while at(i) == '#' {
                    n += 1;
                    i += 1;
                }
                i = skip_string(i + 1, Some(n), &mut line);
                push(&mut out, Tok::Lit);
            } else if w == "r" && at(i) == '#' && is_ident_start(at(i + 1)) {
                // raw identifier r#name
                let s = i + 1;
                i = s;
                while i < c.len() && is_ident_continue(c[i]) {
                    i += 1;
                }
                push(&mut out, Tok::Ident(c[s..i].iter().collect()));
            } else if w == "b" && at(i) == '\'' {
                // byte literal b'x' / b'\n'
                i += 1;
                i += if at(i) == '\\' { 2 } else { 1 };
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
                push(&mut out, Tok::Lit);
            } else {
                push(&mut out, Tok::Ident(w));
            }
        } else if ch == ':' && at(i + 1) == ':' {
            i += 2;
            push(&mut out, Tok::Sep);
        } else {
            i += 1;
            push(&mut out, Tok::Punct(ch));
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Paths a file refers to
// ---------------------------------------------------------------------------------------------

/// A path one file names, made absolute (segments after `crate`, items included).
#[derive(Debug, Clone, PartialEq)]
struct Reference {
    line: usize,
    /// The path as written, e.g. `super::stats::percentile`.
    written: String,
    /// Absolute module path plus items, without `crate`, e.g. `["study", "stats", "percentile"]`.
    absolute: Vec<String>,
}

/// The module a file under `src/` defines: `lib.rs` → `[]`, `a/mod.rs` → `[a]`, `a/b.rs` → `[a, b]`.
fn file_module(file: &str) -> Vec<String> {
    let mut segs: Vec<String> = file.split('/').map(str::to_string).collect();
    let last = segs.pop().unwrap_or_default();
    if last != "mod.rs" && last != "lib.rs" && last != "main.rs" {
        segs.push(last.trim_end_matches(".rs").to_string());
    }
    segs
}

fn is_punct(t: Option<&Token>, p: char) -> bool {
    matches!(t, Some(Token { tok: Tok::Punct(q), .. }) if *q == p)
}

fn is_ident(t: Option<&Token>, w: &str) -> bool {
    matches!(t, Some(Token { tok: Tok::Ident(s), .. }) if s == w)
}

fn ident(t: Option<&Token>) -> Option<&str> {
    match t {
        Some(Token {
            tok: Tok::Ident(s), ..
        }) => Some(s),
        _ => None,
    }
}

/// `#[cfg(test)]` at `i` (or `#![cfg(test)]` when `inner`): the index after its `]`.
fn cfg_test_attr(t: &[Token], i: usize) -> Option<(usize, bool)> {
    if !is_punct(t.get(i), '#') {
        return None;
    }
    let (j, inner) = if is_punct(t.get(i + 1), '!') {
        (i + 2, true)
    } else {
        (i + 1, false)
    };
    let ok = is_punct(t.get(j), '[')
        && is_ident(t.get(j + 1), "cfg")
        && is_punct(t.get(j + 2), '(')
        && is_ident(t.get(j + 3), "test")
        && is_punct(t.get(j + 4), ')')
        && is_punct(t.get(j + 5), ']');
    ok.then_some((j + 6, inner))
}

/// Index after the matching close of the opener at `i` (`{`, `[` or `(`).
fn matching_close(t: &[Token], i: usize) -> usize {
    let mut depth = 0usize;
    let mut j = i;
    while j < t.len() {
        match t[j].tok {
            Tok::Punct('{' | '[' | '(') => depth += 1,
            Tok::Punct('}' | ']' | ')') => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return j + 1;
                }
            }
            _ => {}
        }
        j += 1;
    }
    j
}

/// The index after the item that starts at `i` (more attributes, then up to a `;` or the end of
/// its first `{ .. }` block, whichever comes first outside brackets).
fn item_end(t: &[Token], mut i: usize) -> usize {
    while is_punct(t.get(i), '#') && is_punct(t.get(i + 1), '[') {
        i = matching_close(t, i + 1);
    }
    while i < t.len() {
        match t[i].tok {
            Tok::Punct(';') => return i + 1,
            Tok::Punct('{') => return matching_close(t, i),
            Tok::Punct('(' | '[') => i = matching_close(t, i),
            // an unbalanced close: the enclosing block ends, so does the item
            Tok::Punct('}' | ')' | ']') => return i,
            _ => i += 1,
        }
    }
    i
}

/// For every token, the module it is in (`None` under `#[cfg(test)]`), and the child modules
/// declared with `mod name;` (absolute paths).
fn scopes(t: &[Token], root: &[String]) -> (Vec<Option<Vec<String>>>, BTreeSet<Vec<String>>) {
    let mut scope: Vec<Option<Vec<String>>> = vec![None; t.len()];
    let mut children = BTreeSet::new();
    // inline modules: (path, brace depth inside them)
    let mut stack: Vec<(Vec<String>, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    while i < t.len() {
        let here = stack.last().map_or_else(|| root.to_vec(), |s| s.0.clone());
        if let Some((after, inner)) = cfg_test_attr(t, i) {
            let end = if inner {
                // `#![cfg(test)]`: the rest of the enclosing module
                if depth == 0 {
                    t.len()
                } else {
                    item_end(t, after)
                }
            } else {
                item_end(t, after)
            };
            i = end.max(i + 1);
            continue;
        }
        scope[i] = Some(here.clone());
        match &t[i].tok {
            Tok::Ident(w) if w == "mod" => {
                if let Some(name) = ident(t.get(i + 1)) {
                    let mut child = here.clone();
                    child.push(name.to_string());
                    if is_punct(t.get(i + 2), '{') {
                        scope[i + 1] = Some(here.clone());
                        depth += 1;
                        scope[i + 2] = Some(child.clone());
                        stack.push((child, depth));
                        i += 3;
                        continue;
                    } else if is_punct(t.get(i + 2), ';') {
                        children.insert(child);
                    }
                }
            }
            Tok::Punct('{') => depth += 1,
            Tok::Punct('}') => {
                if stack.last().is_some_and(|s| s.1 == depth) {
                    stack.pop();
                }
                depth = depth.saturating_sub(1);
            }
            _ => {}
        }
        i += 1;
    }
    (scope, children)
}

/// A path as written (`self` inside braces folded into its parent), with the line of its end.
type Leaf = (usize, Vec<String>);

/// Parses a use tree (or an inline path) at `i`; pushes every leaf path to `out`. Returns the
/// index after it.
fn parse_tree(t: &[Token], mut i: usize, prefix: &[String], out: &mut Vec<Leaf>) -> usize {
    let mut segs = prefix.to_vec();
    if prefix.is_empty() && matches!(t.get(i).map(|x| &x.tok), Some(Tok::Sep)) {
        segs.push("::".to_string());
        i += 1;
    }
    loop {
        match t.get(i).map(|x| &x.tok) {
            Some(Tok::Ident(s)) => {
                // `a::{self, b}`: the `self` names `a` itself
                if s != "self" || segs.is_empty() {
                    segs.push(s.clone());
                }
                i += 1;
                if matches!(t.get(i).map(|x| &x.tok), Some(Tok::Sep)) {
                    i += 1;
                    continue;
                }
                let line = t[i - 1].line;
                if is_ident(t.get(i), "as") {
                    i += 2;
                }
                out.push((line, segs));
                return i;
            }
            Some(Tok::Punct('*')) => {
                out.push((t[i].line, segs));
                return i + 1;
            }
            Some(Tok::Punct('{')) => {
                i += 1;
                loop {
                    match t.get(i).map(|x| &x.tok) {
                        None => return i,
                        Some(Tok::Punct('}')) => return i + 1,
                        Some(Tok::Punct(',')) => i += 1,
                        _ => {
                            let next = parse_tree(t, i, &segs, out);
                            // not a path: step over it
                            i = next.max(i + 1);
                        }
                    }
                }
            }
            _ => {
                if segs.len() > prefix.len() {
                    out.push((t[i - 1].line, segs));
                }
                return i;
            }
        }
    }
}

/// Makes a written path absolute from module `here`; `None` when it is not the crate's
/// (std, a dependency, a local name).
fn absolute(
    here: &[String],
    written: &[String],
    children: &BTreeSet<Vec<String>>,
) -> Option<Vec<String>> {
    let first = written.first()?;
    let mut rest = &written[1..];
    let mut abs: Vec<String> = match first.as_str() {
        "crate" => Vec::new(),
        "self" => here.to_vec(),
        "super" => {
            let mut m = here.to_vec();
            m.pop()?;
            while rest.first().is_some_and(|s| s == "super") {
                m.pop()?;
                rest = &rest[1..];
            }
            m
        }
        name => {
            let mut m = here.to_vec();
            m.push(name.to_string());
            if !children.contains(&m) {
                return None;
            }
            m
        }
    };
    abs.extend(rest.iter().filter(|s| *s != "self").cloned());
    Some(abs)
}

/// Every crate path file `file` (its text lexed to `t`) refers to.
fn references(file: &str, text: &str) -> Vec<Reference> {
    let t = lex(text);
    let root = file_module(file);
    let (scope, children) = scopes(&t, &root);
    let starts_path = |i: usize, here: &[String]| -> bool {
        let Some(w) = ident(t.get(i)) else {
            return false;
        };
        if !matches!(t.get(i + 1).map(|x| &x.tok), Some(Tok::Sep)) {
            return false;
        }
        if i > 0 && matches!(t[i - 1].tok, Tok::Sep) {
            return false; // middle of a path
        }
        // `pub(in crate::a)` is visibility, not a reference
        if i >= 2 && is_ident(t.get(i - 1), "in") && is_punct(t.get(i - 2), '(') {
            return false;
        }
        let mut child = here.to_vec();
        child.push(w.to_string());
        matches!(w, "crate" | "super" | "self") || children.contains(&child)
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.len() {
        let Some(here) = &scope[i] else {
            i += 1;
            continue;
        };
        let mut leaves = Vec::new();
        let next = if is_ident(t.get(i), "use") {
            let mut j = i + 1;
            while j < t.len() && !is_punct(t.get(j), ';') && scope[j].is_some() {
                let k = parse_tree(&t, j, &[], &mut leaves);
                j = k.max(j + 1);
            }
            j
        } else if starts_path(i, here) {
            parse_tree(&t, i, &[], &mut leaves)
        } else {
            i + 1
        };
        for (line, w) in leaves {
            if let Some(abs) = absolute(here, &w, &children) {
                out.push(Reference {
                    line,
                    written: w.join("::"),
                    absolute: abs,
                });
            }
        }
        i = next.max(i + 1);
    }
    out
}

/// The file defining module `m`, if it is in `files`.
fn module_file(files: &BTreeSet<String>, m: &[String]) -> Option<String> {
    if m.is_empty() {
        return files.contains("lib.rs").then(|| "lib.rs".to_string());
    }
    let base = m.join("/");
    [format!("{base}.rs"), format!("{base}/mod.rs")]
        .into_iter()
        .find(|f| files.contains(f))
}

/// The file defining the deepest module an absolute path names.
fn resolve(files: &BTreeSet<String>, abs: &[String]) -> Option<String> {
    (0..=abs.len())
        .rev()
        .find_map(|k| module_file(files, &abs[..k]))
}

/// The modules the binary declares itself (`mod x;` in `main.rs`): their files belong to
/// the binary, not to the library.
fn binary_modules(files: &Files) -> BTreeSet<String> {
    let Some(main) = files.get("main.rs") else {
        return BTreeSet::new();
    };
    main.lines()
        .filter_map(|l| {
            let l = l.trim();
            let rest = l
                .strip_prefix("pub mod ")
                .or_else(|| l.strip_prefix("mod "))?;
            let name = rest.strip_suffix(';')?.trim();
            (!name.is_empty() && name.chars().all(|c| c.is_alphanumeric() || c == '_'))
                .then(|| name.to_string())
        })
        .flat_map(|m| [format!("{m}.rs"), format!("{m}/")])
        .collect()
}

/// Files whose imports count: all but the binary (with its own modules) and test files.
fn library_files(files: &Files) -> Files {
    let binary = binary_modules(files);
    files
        .iter()
        .filter(|(k, _)| {
            let name = k.rsplit('/').next().unwrap_or(k);
            k.as_str() != "main.rs"
                && !k.starts_with("bin/")
                && name != "tests.rs"
                && !binary
                    .iter()
                    .any(|b| *k == b || (b.ends_with('/') && k.starts_with(b)))
        })
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect()
}

/// The top-level module of a file: `planning` for `planning/run.rs`, `geometry` for
/// `geometry.rs`; `None` for the crate root.
fn top_module(file: &str) -> Option<String> {
    match file.split_once('/') {
        Some((m, _)) => Some(m.to_string()),
        None if file == "lib.rs" => None,
        None => Some(file.trim_end_matches(".rs").to_string()),
    }
}

/// The file graph collapsed to top-level modules (edges inside a module dropped).
fn module_graph(g: &Graph) -> Graph {
    let mut m = Graph::new();
    for (from, to) in g {
        let Some(a) = top_module(from) else { continue };
        let edges = m.entry(a.clone()).or_default();
        for (t, e) in to {
            if let Some(b) = top_module(t)
                && b != a
            {
                edges.entry(b).or_insert_with(|| Evidence {
                    line: e.line,
                    path: format!("{from}: {}", e.path),
                });
            }
        }
    }
    m
}

fn check_module_dag(files: &Files) -> Result<(), String> {
    let g = module_graph(&import_graph(files));
    let cs = cycles(&g);
    if cs.is_empty() {
        return Ok(());
    }
    let mut m = format!("{} cycle(s) between top-level modules:\n", cs.len());
    for c in &cs {
        writeln!(m, "  {}", c.join(" <-> ")).unwrap();
        for a in c {
            for (b, e) in &g[a] {
                if c.contains(b) {
                    writeln!(m, "      {a} -> {b}   (line {}: {})", e.line, e.path).unwrap();
                }
            }
        }
    }
    Err(m)
}

fn import_graph(files: &Files) -> Graph {
    let files = library_files(files);
    let names: BTreeSet<String> = files.keys().cloned().collect();
    let mut g = Graph::new();
    for (f, text) in &files {
        let edges = g.entry(f.clone()).or_default();
        for r in references(f, text) {
            if let Some(to) = resolve(&names, &r.absolute)
                && to != *f
            {
                edges.entry(to).or_insert(Evidence {
                    line: r.line,
                    path: r.written,
                });
            }
        }
    }
    g
}

// ---------------------------------------------------------------------------------------------
// Cycles: Tarjan's strongly connected components
// ---------------------------------------------------------------------------------------------

/// Strongly connected components with more than one file (self-edges never form one), each
/// sorted, in sorted order.
fn cycles(g: &Graph) -> Vec<Vec<String>> {
    struct Tarjan<'a> {
        g: &'a Graph,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        on_stack: BTreeSet<&'a str>,
        stack: Vec<&'a str>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    impl<'a> Tarjan<'a> {
        fn visit(&mut self, v: &'a str) {
            self.index.insert(v, self.next);
            self.low.insert(v, self.next);
            self.next += 1;
            self.stack.push(v);
            self.on_stack.insert(v);
            if let Some(edges) = self.g.get(v) {
                for w in edges.keys() {
                    let w = w.as_str();
                    if w == v {
                        continue;
                    }
                    if !self.index.contains_key(w) {
                        self.visit(w);
                        let lw = self.low[w];
                        let lv = self.low.get_mut(v).unwrap();
                        *lv = (*lv).min(lw);
                    } else if self.on_stack.contains(w) {
                        let iw = self.index[w];
                        let lv = self.low.get_mut(v).unwrap();
                        *lv = (*lv).min(iw);
                    }
                }
            }
            if self.low[v] == self.index[v] {
                let mut comp = Vec::new();
                loop {
                    let w = self.stack.pop().unwrap();
                    self.on_stack.remove(w);
                    comp.push(w.to_string());
                    if w == v {
                        break;
                    }
                }
                if comp.len() > 1 {
                    comp.sort();
                    self.out.push(comp);
                }
            }
        }
    }
    let mut t = Tarjan {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        on_stack: BTreeSet::new(),
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    // nodes that only appear as targets are visited too
    let nodes: BTreeSet<&str> = g
        .iter()
        .flat_map(|(k, e)| std::iter::once(k.as_str()).chain(e.keys().map(String::as_str)))
        .collect();
    for v in nodes {
        if !t.index.contains_key(v) {
            t.visit(v);
        }
    }
    t.out.sort();
    t.out
}

fn check_no_cycles(files: &Files) -> Result<(), String> {
    let g = import_graph(files);
    let cs = cycles(&g);
    if cs.is_empty() {
        return Ok(());
    }
    let mut m = format!("{} import cycle(s) between files under src/:\n", cs.len());
    for c in &cs {
        let members: BTreeSet<&String> = c.iter().collect();
        writeln!(
            m,
            "  cycle of {} files: {}",
            c.len(),
            c.iter()
                .map(|f| format!("src/{f}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
        .unwrap();
        for f in c {
            for (to, e) in g.get(f).into_iter().flatten() {
                if members.contains(to) {
                    writeln!(
                        m,
                        "      src/{f} -> src/{to}   (line {}: {})",
                        e.line, e.path
                    )
                    .unwrap();
                }
            }
        }
    }
    Err(m)
}

// ---------------------------------------------------------------------------------------------
// The tree
// ---------------------------------------------------------------------------------------------

#[test]
fn no_src_file_is_over_the_line_limit() {
    if let Err(m) = check_line_limit(&src_files(), MAX_LINES) {
        panic!("{m}");
    }
}

#[test]
fn no_import_cycles_between_src_files() {
    if let Err(m) = check_no_cycles(&src_files()) {
        panic!("{m}");
    }
}

#[test]
fn top_level_modules_depend_on_each_other_one_way() {
    if let Err(m) = check_module_dag(&src_files()) {
        panic!("{m}");
    }
}

#[test]
fn module_cycles_are_found_even_without_file_cycles() {
    // io/a.rs -> render/b.rs and render/c.rs -> io/d.rs: no two files import each other,
    // but io and render do
    let t = files(&[
        ("lib.rs", "pub mod io; pub mod render;"),
        ("io/mod.rs", "pub mod a; pub mod d;"),
        ("io/a.rs", "use crate::render::b::f;"),
        ("io/d.rs", "pub fn g() {}"),
        ("render/mod.rs", "pub mod b; pub mod c;"),
        ("render/b.rs", "pub fn f() {}"),
        ("render/c.rs", "use crate::io::d::g;"),
    ]);
    assert!(check_no_cycles(&t).is_ok());
    let e = check_module_dag(&t).unwrap_err();
    assert!(e.contains("io <-> render"), "{e}");
    // the binary's own modules are not library modules
    let t = files(&[
        ("lib.rs", "pub mod a;"),
        ("a.rs", "pub fn f() {}"),
        ("main.rs", "mod progress;\nfn main() {}"),
        ("progress.rs", "use crate::a::f;"),
    ]);
    assert!(!library_files(&t).contains_key("progress.rs"));
    assert!(library_files(&t).contains_key("a.rs"));
}

// ---------------------------------------------------------------------------------------------
// The checks themselves, on synthetic trees
// ---------------------------------------------------------------------------------------------

fn files(entries: &[(&str, &str)]) -> Files {
    entries
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn edges(g: &Graph, from: &str) -> Vec<String> {
    g.get(from)
        .map(|e| e.keys().cloned().collect())
        .unwrap_or_default()
}

fn abs_refs(file: &str, text: &str) -> Vec<String> {
    references(file, text)
        .into_iter()
        .map(|r| r.absolute.join("::"))
        .collect()
}

#[test]
fn line_limit_flags_only_longer_files() {
    let long = "x\n".repeat(701);
    let exact = "x\n".repeat(700);
    let fs = files(&[("lib.rs", "mod a;\n"), ("a/b.rs", &long), ("c.rs", &exact)]);
    assert_eq!(oversized(&fs, 700), vec![("a/b.rs".to_string(), 701)]);
    let m = check_line_limit(&fs, 700).unwrap_err();
    assert!(m.contains("src/a/b.rs: 701 lines"), "{m}");
    assert!(!m.contains("c.rs"), "{m}");
    assert!(check_line_limit(&files(&[("c.rs", &exact)]), 700).is_ok());
}

#[test]
fn cycle_detector_finds_a_two_cycle() {
    let fs = files(&[
        ("lib.rs", "pub mod a; pub mod b;"),
        ("a.rs", "use crate::b::Thing;"),
        ("b.rs", "pub fn f() { super::a::g() }"),
    ]);
    let g = import_graph(&fs);
    assert_eq!(
        cycles(&g),
        vec![vec!["a.rs".to_string(), "b.rs".to_string()]]
    );
    let m = check_no_cycles(&fs).unwrap_err();
    assert!(
        m.contains("src/a.rs -> src/b.rs   (line 1: crate::b::Thing)"),
        "{m}"
    );
    assert!(
        m.contains("src/b.rs -> src/a.rs   (line 1: super::a::g)"),
        "{m}"
    );
}

#[test]
fn cycle_detector_finds_a_three_cycle_and_a_separate_two_cycle() {
    let fs = files(&[
        ("lib.rs", "pub mod x; pub mod p; pub mod q;"),
        ("x/mod.rs", "pub mod a; pub mod b; pub mod c;"),
        ("x/a.rs", "use super::b;"),
        ("x/b.rs", "use crate::x::c::C;"),
        ("x/c.rs", "fn f() { crate::x::a::A::new(); }"),
        ("p.rs", "use crate::q::Q;"),
        ("q.rs", "use crate::p::P;"),
    ]);
    let cs = cycles(&import_graph(&fs));
    assert_eq!(
        cs,
        vec![
            vec!["p.rs".to_string(), "q.rs".to_string()],
            vec![
                "x/a.rs".to_string(),
                "x/b.rs".to_string(),
                "x/c.rs".to_string()
            ],
        ]
    );
}

#[test]
fn cycle_detector_accepts_a_dag_and_ignores_self_edges() {
    // diamond a -> {b, c} -> d, plus a file naming itself by its absolute path
    let fs = files(&[
        ("lib.rs", "pub mod a; pub mod b; pub mod c; pub mod d;"),
        ("a.rs", "use crate::{b::B, c::C};"),
        ("b.rs", "use crate::d::D; use crate::b::B as Me;"),
        ("c.rs", "use super::d;"),
        ("d.rs", "fn f() { self::g(); crate::d::g(); }"),
    ]);
    let g = import_graph(&fs);
    assert_eq!(edges(&g, "a.rs"), vec!["b.rs", "c.rs"]);
    assert_eq!(edges(&g, "b.rs"), vec!["d.rs"]);
    assert_eq!(edges(&g, "d.rs"), Vec::<String>::new());
    assert!(cycles(&g).is_empty());
    assert!(check_no_cycles(&fs).is_ok());
}

#[test]
fn cycle_detector_on_a_hand_built_graph() {
    let mut g = Graph::new();
    let e = || Evidence {
        line: 1,
        path: String::new(),
    };
    for (a, b) in [
        ("1", "2"),
        ("2", "3"),
        ("3", "1"),
        ("3", "4"),
        ("4", "4"),
        ("5", "4"),
    ] {
        g.entry(a.to_string())
            .or_default()
            .insert(b.to_string(), e());
    }
    assert_eq!(
        cycles(&g),
        vec![vec!["1".to_string(), "2".to_string(), "3".to_string()]]
    );
    g.get_mut("3").unwrap().remove("1");
    assert!(cycles(&g).is_empty());
}

#[test]
fn resolver_handles_nested_braces_self_globs_and_multiline_use() {
    let text = "use crate::a::b::{\n    c,\n    d::{self, e as E},\n    f::*,\n};\nuse std::{fmt, io};\nuse rand::Rng;";
    assert_eq!(
        abs_refs("z.rs", text),
        vec!["a::b::c", "a::b::d", "a::b::d::e", "a::b::f"]
    );
    let r = references("z.rs", text);
    assert_eq!(r[2].line, 3);
    assert_eq!(r[2].written, "crate::a::b::d::e");
    assert_eq!(
        abs_refs("z.rs", "use crate::{self as me, x::{y::{Z}}};"),
        vec!["", "x::y::Z"]
    );
}

#[test]
fn resolver_handles_super_from_files_and_mod_rs() {
    assert_eq!(
        abs_refs("x/y.rs", "use super::stats::percentile;"),
        vec!["x::stats::percentile"]
    );
    assert_eq!(
        abs_refs("x/mod.rs", "use super::geometry::P;"),
        vec!["geometry::P"]
    );
    assert_eq!(
        abs_refs("x/y/z.rs", "use super::super::w::W;"),
        vec!["x::w::W"]
    );
    assert_eq!(
        abs_refs("x/y.rs", "use super::{self, Q};"),
        vec!["x", "x::Q"]
    );
    assert_eq!(abs_refs("x/y.rs", "use super::*;"), vec!["x"]);
    // past the crate root: not a path of this crate
    assert!(abs_refs("lib.rs", "use super::nothing;").is_empty());
}

#[test]
fn resolver_handles_inline_paths() {
    let text = "fn f() {\n    let c = crate::planning::validity::Checker::new(&p);\n    \
                let q = super::stats::percentile(&v, 0.5);\n    let t = crate::a::T::<u8>::default();\n    \
                let s = std::path::Path::new(\"x\");\n    let w = x::y;\n}";
    let r = references("study/sweep.rs", text);
    let got: Vec<_> = r.iter().map(|r| (r.line, r.absolute.join("::"))).collect();
    assert_eq!(
        got,
        vec![
            (2, "planning::validity::Checker::new".to_string()),
            (3, "study::stats::percentile".to_string()),
            (4, "a::T".to_string()),
        ]
    );
}

#[test]
fn resolver_picks_the_deepest_module_file() {
    let names: BTreeSet<String> = ["lib.rs", "a/mod.rs", "a/b.rs", "a/c/mod.rs", "d.rs"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let p = |s: &str| -> Vec<String> {
        if s.is_empty() {
            Vec::new()
        } else {
            s.split("::").map(str::to_string).collect()
        }
    };
    assert_eq!(
        resolve(&names, &p("a::b::Item::f")).as_deref(),
        Some("a/b.rs")
    );
    assert_eq!(
        resolve(&names, &p("a::c::Item")).as_deref(),
        Some("a/c/mod.rs")
    );
    assert_eq!(resolve(&names, &p("a::Item")).as_deref(), Some("a/mod.rs"));
    assert_eq!(resolve(&names, &p("d::e::f")).as_deref(), Some("d.rs"));
    assert_eq!(resolve(&names, &p("Item")).as_deref(), Some("lib.rs"));
    assert_eq!(resolve(&names, &p("")).as_deref(), Some("lib.rs"));
}

#[test]
fn mod_declarations_are_not_edges_but_child_reexports_are() {
    let fs = files(&[
        ("lib.rs", "pub mod p;"),
        (
            "p/mod.rs",
            "pub mod a;\nmod b;\npub mod c;\npub use a::A;\nfn f() { b::helper(); }",
        ),
        ("p/a.rs", ""),
        ("p/b.rs", ""),
        ("p/c.rs", "use crate::p::Shared;"),
    ]);
    let g = import_graph(&fs);
    assert_eq!(edges(&g, "lib.rs"), Vec::<String>::new());
    assert_eq!(edges(&g, "p/mod.rs"), vec!["p/a.rs", "p/b.rs"]);
    assert_eq!(edges(&g, "p/c.rs"), vec!["p/mod.rs"]);
    assert!(cycles(&g).is_empty());
    // once mod.rs names c too, c and mod.rs form a cycle
    let mut fs = fs;
    fs.get_mut("p/mod.rs").unwrap().push_str("\npub use c::C;");
    assert_eq!(
        cycles(&import_graph(&fs)),
        vec![vec!["p/c.rs".to_string(), "p/mod.rs".to_string()]]
    );
}

#[test]
fn comments_strings_and_test_code_are_not_references() {
    let text = r###"//! See [`crate::b::B`].
/// Uses [`super::b`] and crate::b::x.
// crate::b::y
/* crate::b::z /* nested crate::b::w */ still crate::b::v */
fn f() -> &'static str {
    let c = '"';
    let l = b'\'';
    let _r = r#"crate::b::raw "quoted""#;
    let _s = "crate::b::s \" crate::b::t";
    'outer: loop { break 'outer; }
    "ok"
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::b::B;
    fn g() { crate::b::h(); }
}
#[cfg(test)]
use crate::b::OnlyInTests;
fn after() { crate::c::real(); }
"###;
    assert_eq!(abs_refs("a.rs", text), vec!["c::real"]);
    let r = references("a.rs", text);
    assert_eq!(r[0].line, 21);
}

#[test]
fn inline_modules_shift_super() {
    // inside `mod inner` of x/y.rs, `super` is x::y itself (a self-edge), `super::super` is x
    let text = "mod inner {\n    use super::Y;\n    use super::super::Z;\n}\nuse super::W;";
    assert_eq!(abs_refs("x/y.rs", text), vec!["x::y::Y", "x::Z", "x::W"]);
}

#[test]
fn excluded_files_do_not_count() {
    let fs = files(&[
        ("lib.rs", "pub mod a;"),
        ("main.rs", "use prrtc::a; fn main() { crate::a::f(); }"),
        ("a/mod.rs", "#[cfg(test)]\nmod tests;\npub fn f() {}"),
        ("a/tests.rs", "use super::*; use crate::a::f;"),
    ]);
    let g = import_graph(&fs);
    assert_eq!(
        g.keys().cloned().collect::<Vec<_>>(),
        vec!["a/mod.rs", "lib.rs"]
    );
    assert!(g.values().all(|e| e.is_empty()));
}
