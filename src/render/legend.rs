//! The legend panel, its swatches, and the metre scale bar. Uses only `mod.rs` and
//! `style.rs` (where the legend types live, since `Scene` holds them).

use std::fmt::Write as _;

use super::Scene;
use super::style::{LEGEND_ROW, LEGEND_W, LegendEntry, Swatch, colour_ramp, escape, num, num_sig};

impl Scene {
    /// Appends a legend row.
    pub(super) fn add_legend(&mut self, label: &str, swatch: Swatch) {
        self.legend.push(LegendEntry {
            label: label.to_string(),
            swatch,
        });
    }

    /// Height of the legend panel [px].
    pub(super) fn legend_height(&self) -> f64 {
        let ramps = self
            .legend
            .iter()
            .filter(|e| matches!(e.swatch, Swatch::Ramp { .. }))
            .count();
        30.0 + LEGEND_ROW * (self.legend.len() + ramps) as f64 + 10.0
    }

    /// The legend panel in pixels.
    pub(super) fn legend_svg(&self, x0: f64, y0: f64) -> String {
        let mut g = format!(
            "<g id=\"legend\" font-size=\"12\">\n<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" \
             fill=\"#ffffff\" stroke=\"#999999\"/>\n<text x=\"{}\" y=\"{}\" font-weight=\"bold\">Legend</text>\n",
            num(x0),
            num(y0),
            num(LEGEND_W),
            num(self.legend_height()),
            num(x0 + 10.0),
            num(y0 + 18.0)
        );
        let mut y = y0 + 30.0;
        let sx = x0 + 10.0;
        for e in &self.legend {
            let cy = y + LEGEND_ROW / 2.0;
            let mut text_y = cy + 4.0;
            match &e.swatch {
                Swatch::Fill {
                    fill,
                    stroke,
                    dashed,
                    opacity,
                } => {
                    let _ = writeln!(
                        g,
                        "<rect x=\"{}\" y=\"{}\" width=\"24\" height=\"12\" fill=\"{}\" fill-opacity=\"{}\" \
                         stroke=\"{}\"{}/>",
                        num(sx),
                        num(cy - 6.0),
                        escape(fill),
                        num(*opacity),
                        escape(stroke),
                        if *dashed {
                            " stroke-dasharray=\"3 2\""
                        } else {
                            ""
                        }
                    );
                }
                Swatch::Line {
                    colour,
                    width_px,
                    dashed,
                } => {
                    let _ = writeln!(
                        g,
                        "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"{}\"{}/>",
                        num(sx),
                        num(cy),
                        num(sx + 24.0),
                        num(cy),
                        escape(colour),
                        num(width_px.max(1.0)),
                        if *dashed {
                            " stroke-dasharray=\"4 3\""
                        } else {
                            ""
                        }
                    );
                }
                Swatch::Dot { colour } => {
                    let _ = writeln!(
                        g,
                        "<circle cx=\"{}\" cy=\"{}\" r=\"3.5\" fill=\"{}\"/>",
                        num(sx + 12.0),
                        num(cy),
                        escape(colour)
                    );
                }
                Swatch::Ring { colour, dashed } => {
                    let _ = writeln!(
                        g,
                        "<circle cx=\"{}\" cy=\"{}\" r=\"6\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"{}/>",
                        num(sx + 12.0),
                        num(cy),
                        escape(colour),
                        if *dashed {
                            " stroke-dasharray=\"3 2\""
                        } else {
                            ""
                        }
                    );
                }
                Swatch::Cross { colour } => {
                    let _ = writeln!(
                        g,
                        "<path d=\"M{} {}l10 10m0 -10l-10 10\" stroke=\"{}\" stroke-width=\"2\"/>",
                        num(sx + 7.0),
                        num(cy - 5.0),
                        escape(colour)
                    );
                }
                Swatch::Box { colour } => {
                    let _ = writeln!(
                        g,
                        "<rect x=\"{}\" y=\"{}\" width=\"24\" height=\"11\" fill=\"none\" stroke=\"{}\"/>",
                        num(sx),
                        num(cy - 5.5),
                        escape(colour)
                    );
                }
                Swatch::Ramp { vmax } => {
                    // label row, then a colour bar row
                    let bar_y = y + LEGEND_ROW + 2.0;
                    let n = 24;
                    let bw = (LEGEND_W - 85.0) / n as f64;
                    for k in 0..n {
                        let _ = writeln!(
                            g,
                            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"8\" fill=\"{}\"/>",
                            num(sx + k as f64 * bw),
                            num(bar_y),
                            num(bw + 0.3),
                            colour_ramp(k as f64 / (n - 1) as f64)
                        );
                    }
                    let _ = writeln!(
                        g,
                        "<text x=\"{}\" y=\"{}\" font-size=\"10\">0</text>\
                         <text x=\"{}\" y=\"{}\" font-size=\"10\">{} m/s</text>",
                        num(sx),
                        num(bar_y + 18.0),
                        num(sx + n as f64 * bw + 4.0),
                        num(bar_y + 8.0),
                        num_sig(*vmax)
                    );
                    let _ = writeln!(
                        g,
                        "<text x=\"{}\" y=\"{}\">{} (speed)</text>",
                        num(sx),
                        num(cy + 4.0),
                        escape(&e.label)
                    );
                    y += 2.0 * LEGEND_ROW;
                    continue;
                }
            }
            text_y = text_y.max(0.0);
            let _ = writeln!(
                g,
                "<text x=\"{}\" y=\"{}\">{}</text>",
                num(sx + 32.0),
                num(text_y),
                escape(&e.label)
            );
            y += LEGEND_ROW;
        }
        g.push_str("</g>\n");
        g
    }

    /// The metre scale bar in pixels, below the map's lower-left corner.
    pub(super) fn scale_bar_svg(&self, x0: f64, y0: f64) -> String {
        let (mw, _) = self.map_px();
        let target = self.size.0.max(self.size.1) / 5.0;
        let len = nice_length(target);
        let px = len * self.s;
        let px = if px.is_finite() {
            px.min(mw.max(1.0))
        } else {
            100.0
        };
        let half = px / 2.0;
        format!(
            "<g id=\"scale-bar\" font-size=\"11\">\n\
             <rect x=\"{x}\" y=\"{y}\" width=\"{h}\" height=\"6\" fill=\"#222222\"/>\n\
             <rect x=\"{xm}\" y=\"{y}\" width=\"{h}\" height=\"6\" fill=\"#ffffff\" stroke=\"#222222\"/>\n\
             <rect x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"6\" fill=\"none\" stroke=\"#222222\"/>\n\
             <text x=\"{x}\" y=\"{ty}\">0</text>\n\
             <text x=\"{xm}\" y=\"{ty}\" text-anchor=\"middle\">{lh}</text>\n\
             <text x=\"{xe}\" y=\"{ty}\" text-anchor=\"middle\">{l} m</text>\n\
             <text x=\"{xs}\" y=\"{ty2}\" fill=\"#555555\">{s} px/m</text>\n</g>\n",
            x = num(x0),
            y = num(y0),
            h = num(half),
            xm = num(x0 + half),
            w = num(px),
            ty = num(y0 + 20.0),
            lh = num_sig(len / 2.0),
            xe = num(x0 + px),
            l = num_sig(len),
            xs = num(x0 + px + 40.0),
            ty2 = num(y0 + 7.0),
            s = num_sig(self.s),
        )
    }
}

/// The 1-2-5 × 10ⁿ length nearest below `target` [m].
pub(super) fn nice_length(target: f64) -> f64 {
    if !target.is_finite() || target <= 0.0 {
        return 1.0;
    }
    let e = target.log10().floor();
    let base = 10f64.powf(e);
    let m = target / base;
    let k = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    k * base
}
