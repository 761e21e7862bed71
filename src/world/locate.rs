//! Maps a field path such as `obstacles[2].kind.width` to the line:column where that value
//! starts in the RON source, so that semantic errors point into the file like syntax errors.
//!
//! This is a small, forgiving RON scanner: it never fails, it only records the start of
//! every value it recognises. A one-element parenthesised group without field names
//! (`Some(x)`, `Pothole(Circle(..))`, `Polygon([..])`) is transparent: its content keeps the
//! enclosing path.

use std::collections::HashMap;

/// One step of a field path.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Seg {
    /// A struct field.
    Field(String),
    /// A list or tuple element.
    Index(usize),
}

/// Renders a path as `a.b[2].c`.
pub fn path_string(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Field(f) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(f);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Open(char),
    Close(char),
    Colon,
    Comma,
    Ident(String),
    Atom,
}

struct Lexer<'a> {
    chars: std::iter::Peekable<std::str::CharIndices<'a>>,
    line: usize,
    col: usize,
}

impl<'a> Lexer<'a> {
    fn bump(&mut self) -> Option<char> {
        let (_, c) = self.chars.next()?;
        if c == '\n' {
            self.line += 1;
            self.col = 1;
        } else {
            self.col += 1;
        }
        Some(c)
    }

    fn peek(&mut self) -> Option<char> {
        self.chars.peek().map(|&(_, c)| c)
    }

    fn tokens(mut self) -> Vec<(Tok, (usize, usize))> {
        let mut out = Vec::new();
        while let Some(c) = self.peek() {
            let pos = (self.line, self.col);
            match c {
                c if c.is_whitespace() => {
                    self.bump();
                }
                '/' => {
                    self.bump();
                    match self.peek() {
                        Some('/') => {
                            while let Some(c) = self.bump() {
                                if c == '\n' {
                                    break;
                                }
                            }
                        }
                        Some('*') => {
                            self.bump();
                            let mut prev = ' ';
                            while let Some(c) = self.bump() {
                                if prev == '*' && c == '/' {
                                    break;
                                }
                                prev = c;
                            }
                        }
                        _ => out.push((Tok::Atom, pos)),
                    }
                }
                '#' => {
                    // attributes such as #![enable(implicit_some)]
                    while let Some(c) = self.bump() {
                        if c == ']' {
                            break;
                        }
                    }
                }
                '"' => {
                    self.bump();
                    let mut esc = false;
                    while let Some(c) = self.bump() {
                        if esc {
                            esc = false;
                        } else if c == '\\' {
                            esc = true;
                        } else if c == '"' {
                            break;
                        }
                    }
                    out.push((Tok::Atom, pos));
                }
                '(' | '[' | '{' => {
                    self.bump();
                    out.push((Tok::Open(c), pos));
                }
                ')' | ']' | '}' => {
                    self.bump();
                    out.push((Tok::Close(c), pos));
                }
                ':' => {
                    self.bump();
                    out.push((Tok::Colon, pos));
                }
                ',' => {
                    self.bump();
                    out.push((Tok::Comma, pos));
                }
                c if c.is_alphabetic() || c == '_' => {
                    let mut s = String::new();
                    while let Some(c) = self.peek() {
                        if c.is_alphanumeric() || c == '_' {
                            s.push(c);
                            self.bump();
                        } else {
                            break;
                        }
                    }
                    out.push((Tok::Ident(s), pos));
                }
                _ => {
                    while let Some(c) = self.peek() {
                        if c.is_whitespace() || "()[]{}:,\"/".contains(c) {
                            break;
                        }
                        self.bump();
                    }
                    out.push((Tok::Atom, pos));
                }
            }
        }
        out
    }
}

/// Start positions (1-based line, column) of every value in a RON text, by path.
pub struct Locator {
    map: HashMap<Vec<Seg>, (usize, usize)>,
}

impl Locator {
    /// Scans `src`.
    pub fn new(src: &str) -> Self {
        let toks = Lexer {
            chars: src.char_indices().peekable(),
            line: 1,
            col: 1,
        }
        .tokens();
        let mut map = HashMap::new();
        let mut i = 0;
        let mut path = Vec::new();
        value(&toks, &mut i, &mut path, &mut map, 0);
        Self { map }
    }

    /// Position of the value at `path`, or of its nearest recorded ancestor.
    pub fn find(&self, path: &[Seg]) -> (usize, usize) {
        let mut p = path.to_vec();
        loop {
            if let Some(&pos) = self.map.get(&p) {
                return pos;
            }
            if p.pop().is_none() {
                return (1, 1);
            }
        }
    }
}

fn value(
    toks: &[(Tok, (usize, usize))],
    i: &mut usize,
    path: &mut Vec<Seg>,
    map: &mut HashMap<Vec<Seg>, (usize, usize)>,
    depth: usize,
) {
    let Some((tok, pos)) = toks.get(*i) else {
        return;
    };
    map.entry(path.clone()).or_insert(*pos);
    if depth > 256 {
        *i = toks.len();
        return;
    }
    match tok {
        Tok::Ident(_) => {
            *i += 1;
            if let Some((Tok::Open('('), _)) = toks.get(*i) {
                group(toks, i, path, map, depth, ')');
            }
        }
        Tok::Open(c) => {
            let close = match c {
                '(' => ')',
                '[' => ']',
                _ => '}',
            };
            group(toks, i, path, map, depth, close);
        }
        _ => *i += 1,
    }
}

/// Parses `( ... )`, `[ ... ]` or `{ ... }` starting at the opening token.
fn group(
    toks: &[(Tok, (usize, usize))],
    i: &mut usize,
    path: &mut Vec<Seg>,
    map: &mut HashMap<Vec<Seg>, (usize, usize)>,
    depth: usize,
    close: char,
) {
    *i += 1; // opening token
    let named = matches!(
        (toks.get(*i), toks.get(*i + 1)),
        (Some((Tok::Ident(_), _)), Some((Tok::Colon, _)))
    ) && close == ')';
    // Count positional elements to decide whether the group is transparent.
    let transparent = !named && close == ')' && count_elements(toks, *i) <= 1;
    let mut index = 0;
    loop {
        match toks.get(*i) {
            None => return,
            Some((Tok::Close(_), _)) => {
                *i += 1;
                return;
            }
            Some((Tok::Comma, _)) => {
                *i += 1;
            }
            Some((Tok::Ident(name), _))
                if named && matches!(toks.get(*i + 1), Some((Tok::Colon, _))) =>
            {
                let name = name.clone();
                *i += 2;
                path.push(Seg::Field(name));
                value(toks, i, path, map, depth + 1);
                path.pop();
            }
            Some(_) if close == '}' => {
                // map: key ':' value; record values by key index
                value(toks, i, &mut path.clone(), &mut HashMap::new(), depth + 1);
                if let Some((Tok::Colon, _)) = toks.get(*i) {
                    *i += 1;
                }
                path.push(Seg::Index(index));
                value(toks, i, path, map, depth + 1);
                path.pop();
                index += 1;
            }
            Some(_) => {
                let before = *i;
                if transparent {
                    value(toks, i, path, map, depth + 1);
                } else {
                    path.push(Seg::Index(index));
                    value(toks, i, path, map, depth + 1);
                    path.pop();
                }
                index += 1;
                if *i == before {
                    *i += 1;
                }
            }
        }
    }
}

fn count_elements(toks: &[(Tok, (usize, usize))], start: usize) -> usize {
    let mut depth = 0usize;
    let mut n = 0;
    let mut seen = false;
    for (t, _) in &toks[start.min(toks.len())..] {
        match t {
            Tok::Open(_) => {
                if depth == 0 && !seen {
                    seen = true;
                }
                depth += 1;
            }
            Tok::Close(_) => {
                if depth == 0 {
                    break;
                }
                depth -= 1;
            }
            Tok::Comma if depth == 0 => {
                if seen {
                    n += 1;
                }
                seen = false;
            }
            _ => {
                if depth == 0 {
                    seen = true;
                }
            }
        }
    }
    if seen {
        n += 1;
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(s: &str) -> Seg {
        Seg::Field(s.into())
    }

    #[test]
    fn finds_nested_fields_and_indices() {
        let src = "World(\n  a: 1.0,\n  obstacles: [\n    (name: \"x\", kind: Vehicle(length: 4.0, width: -1.0)),\n    (name: \"y\"),\n  ],\n  p: Some(3.0),\n)";
        let l = Locator::new(src);
        assert_eq!(l.find(&[f("a")]), (2, 6));
        assert_eq!(
            l.find(&[f("obstacles"), Seg::Index(0), f("kind"), f("width")]),
            (4, 51)
        );
        assert_eq!(l.find(&[f("obstacles"), Seg::Index(1), f("name")]), (5, 12));
        assert_eq!(l.find(&[f("p")]), (7, 6));
        // unknown leaf falls back to the nearest ancestor
        assert_eq!(l.find(&[f("obstacles"), Seg::Index(1), f("kind")]), (5, 5));
    }

    #[test]
    fn tuples_are_indexed() {
        let l = Locator::new("(pts: [(0.0, 1.0), (2.0, 3.0)])");
        assert_eq!(l.find(&[f("pts"), Seg::Index(1), Seg::Index(1)]), (1, 26));
    }
}
