//! Small helpers over `roxmltree`: element children, numbers with located errors.

use roxmltree::{Document, Node};

use super::ImportError;
use crate::geometry::P;
use crate::world::MAX_COORD;

/// The document being read, for located errors.
pub(crate) struct Ctx<'a> {
    /// File name in errors.
    pub file: &'a str,
    /// The parsed document.
    pub doc: &'a Document<'a>,
}

/// An XML element node.
pub(crate) type El<'a> = Node<'a, 'a>;

impl<'a> Ctx<'a> {
    /// A located error at `node`.
    pub fn err(&self, node: El<'_>, message: impl Into<String>) -> ImportError {
        let (line, col) = self.at(node);
        ImportError::Located {
            file: self.file.into(),
            line,
            col,
            message: message.into(),
        }
    }

    /// Where `node` starts: (line, column), from 1.
    pub fn at(&self, node: El<'_>) -> (u32, u32) {
        let pos = self.doc.text_pos_at(node.range().start);
        (pos.row, pos.col)
    }

    /// The error of an element that the format does not allow at this place.
    pub fn unknown(&self, node: El<'_>, parent: &str) -> ImportError {
        self.err(
            node,
            format!(
                "unknown element <{}> in <{parent}> (not in the CommonRoad 2020a schema)",
                node.tag_name().name()
            ),
        )
    }

    /// The one child element named `name`, if any.
    pub fn child(&self, node: El<'a>, name: &str) -> Option<El<'a>> {
        elements(node).find(|c| c.tag_name().name() == name)
    }

    /// The child element named `name`, or a located error.
    pub fn need(&self, node: El<'a>, name: &str) -> Result<El<'a>, ImportError> {
        self.child(node, name).ok_or_else(|| {
            self.err(
                node,
                format!("<{}> needs a <{name}> element", node.tag_name().name()),
            )
        })
    }

    /// The finite number in the text of `node`.
    /// All text children are read (`<x>1<!-- -->0.0</x>` is 10.0, not 1.0); an element
    /// inside a number is an error.
    pub fn number(&self, node: El<'_>) -> Result<f64, ImportError> {
        if let Some(c) = elements(node).next() {
            return Err(self.err(
                c,
                format!(
                    "<{}> is a number: it cannot hold the element <{}>",
                    node.tag_name().name(),
                    c.tag_name().name()
                ),
            ));
        }
        let all: String = node
            .children()
            .filter(|c| c.is_text())
            .filter_map(|c| c.text())
            .collect();
        let t = all.trim();
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() && v.abs() > MAX_COORD => Err(self.err(
                node,
                format!(
                    "<{}>: {:?} is over the world format's magnitude limit ({MAX_COORD:e})",
                    node.tag_name().name(),
                    short(t)
                ),
            )),
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.err(
                node,
                format!(
                    "<{}>: expected a finite number, got {:?}",
                    node.tag_name().name(),
                    short(t)
                ),
            )),
        }
    }

    /// The number in child `name` of `node`.
    pub fn num_child(&self, node: El<'a>, name: &str) -> Result<f64, ImportError> {
        self.number(self.need(node, name)?)
    }

    /// The number in child `name`, or `default` when it is absent.
    pub fn num_or(&self, node: El<'a>, name: &str, default: f64) -> Result<f64, ImportError> {
        match self.child(node, name) {
            Some(c) => self.number(c),
            None => Ok(default),
        }
    }

    /// A `<point><x/><y/>[<z/>]</point>` [m] (z is ignored: the map is planar).
    pub fn point(&self, node: El<'a>) -> Result<P, ImportError> {
        for c in elements(node) {
            if !matches!(c.tag_name().name(), "x" | "y" | "z") {
                return Err(self.unknown(c, "point"));
            }
        }
        Ok(P::new(
            self.num_child(node, "x")?,
            self.num_child(node, "y")?,
        ))
    }

    /// A value `<exact>v</exact>` or `<intervalStart>a</intervalStart><intervalEnd>b</intervalEnd>`
    /// as `(low, high)`.
    pub fn interval(&self, node: El<'a>) -> Result<(f64, f64), ImportError> {
        if let Some(e) = self.child(node, "exact") {
            let v = self.number(e)?;
            return Ok((v, v));
        }
        let lo = self.child(node, "intervalStart");
        let hi = self.child(node, "intervalEnd");
        match (lo, hi) {
            (Some(a), Some(b)) => {
                let (lo, hi) = (self.number(a)?, self.number(b)?);
                if lo > hi {
                    return Err(self.err(
                        node,
                        format!(
                            "<{}>: intervalStart {lo} is after intervalEnd {hi}",
                            node.tag_name().name()
                        ),
                    ));
                }
                Ok((lo, hi))
            }
            _ => Err(self.err(
                node,
                format!(
                    "<{}> needs <exact> or <intervalStart> and <intervalEnd>",
                    node.tag_name().name()
                ),
            )),
        }
    }

    /// The value of attribute `name`, or a located error.
    pub fn attr(&self, node: El<'a>, name: &str) -> Result<&'a str, ImportError> {
        node.attribute(name).ok_or_else(|| {
            self.err(
                node,
                format!("<{}> needs the attribute {name}", node.tag_name().name()),
            )
        })
    }
}

/// The element children of `node`.
pub(crate) fn elements<'a>(node: El<'a>) -> impl Iterator<Item = El<'a>> {
    node.children().filter(|c| c.is_element())
}

/// `v`, cut to 40 characters for a message.
pub(crate) fn short(v: &str) -> String {
    match v.char_indices().nth(40) {
        Some((i, _)) => format!("{}…", &v[..i]),
        None => v.to_string(),
    }
}
