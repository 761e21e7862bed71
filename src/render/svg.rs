//! Assembling the standalone SVG document and writing it to a file atomically. Uses
//! `mod.rs`, `style.rs` and `legend.rs`.

use std::fmt::Write as _;

use super::Scene;
use super::style::{BOTTOM_H, LEGEND_W, MARGIN, TITLE_H, escape, num, num_sig};

impl Scene {
    /// Picture width and height [px].
    pub fn size_px(&self) -> (f64, f64) {
        let (mw, mh) = self.map_px();
        let width = MARGIN + mw + MARGIN + LEGEND_W + MARGIN;
        let legend_h = self.legend_height();
        let height = (TITLE_H + mh + BOTTOM_H).max(TITLE_H + legend_h + MARGIN);
        (width.ceil(), height.ceil())
    }

    /// The transform from world metres (relative to the origin) to pixels, as SVG `matrix`
    /// parameters `(a, b, c, d, e, f)`.
    pub(super) fn matrix(&self) -> [f64; 6] {
        let (_, mh) = self.map_px();
        [self.s, 0.0, 0.0, -self.s, MARGIN, TITLE_H + mh]
    }

    /// The whole picture as a standalone SVG 1.1 document.
    pub fn to_svg(&self) -> String {
        let (width, height) = self.size_px();
        let (mw, mh) = self.map_px();
        let m = self.matrix();
        let mut out = String::with_capacity(self.base.len() + 4096);
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"Helvetica, Arial, sans-serif\">",
            w = num(width),
            h = num(height)
        );
        let _ = writeln!(out, "<title>{}</title>", escape(&self.title));
        let _ = writeln!(
            out,
            "<defs><clipPath id=\"map-clip\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath></defs>",
            num(MARGIN - 1.0),
            num(TITLE_H - 1.0),
            num(mw + 2.0),
            num(mh + 2.0)
        );
        let _ = writeln!(
            out,
            "<rect id=\"background\" x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
            num(width),
            num(height)
        );
        let _ = writeln!(
            out,
            "<text id=\"title\" x=\"{}\" y=\"28\" font-size=\"18\" font-weight=\"bold\">{}</text>",
            num(MARGIN),
            escape(&self.title)
        );
        let _ = writeln!(
            out,
            "<g clip-path=\"url(#map-clip)\">\n<g id=\"map\" transform=\"matrix({} {} {} {} {} {})\">",
            num_sig(m[0]),
            num(m[1]),
            num(m[2]),
            num_sig(m[3]),
            num(m[4]),
            num(m[5])
        );
        let _ = writeln!(out, "<g id=\"base\">\n{}</g>", self.base);
        for l in &self.layers {
            let _ = writeln!(out, "<g id=\"{}\">\n{}</g>", l.id, l.body);
        }
        out.push_str("</g>\n</g>\n");
        out.push_str(&self.legend_svg(MARGIN + mw + MARGIN, TITLE_H));
        out.push_str(&self.scale_bar_svg(MARGIN, TITLE_H + mh + 16.0));
        out.push_str("</svg>\n");
        out
    }
}
