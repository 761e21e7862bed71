//! `safety_radius.svg` / `.png`: incident rate (Wilson 95 % bars) and max cross-track error
//! (mean, p5–p95 bars) against the safety radius r_s, one line per world, with r_s = w/2
//! (zero margin) and the paper's r_s = w marked. One legend right of both panels, outside
//! the data; the worlds' points and bars at one radius are dodged side by side; each y axis
//! fits its data (and bars) with 15 % headroom.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::manifest::{Manifest, StudyError};
use super::summary::SummaryRow;

const COLOURS: [RGBColor; 6] = [
    RGBColor(0x15, 0x65, 0xc0),
    RGBColor(0xd8, 0x1b, 0x60),
    RGBColor(0x2e, 0x7d, 0x32),
    RGBColor(0xef, 0x6c, 0x00),
    RGBColor(0x6a, 0x1b, 0x9a),
    RGBColor(0x00, 0x83, 0x8f),
];

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled DejaVu Sans as plotters' `sans-serif` (once).
pub(super) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Top of the incident-rate axis: the largest rate or upper Wilson bound with 15 %
/// headroom (at least 0.05, at most 1.05), so the data fill the panel.
pub fn incident_axis_max(s: &[SummaryRow]) -> f64 {
    let m = s
        .iter()
        .flat_map(|r| [r.incident_rate, r.incident_rate_hi95])
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    (m * 1.15).clamp(0.05, 1.05)
}

/// Top of the cross-track axis: the largest mean or p95 with 15 % headroom (at least 0.05).
fn error_axis_max(s: &[SummaryRow]) -> f64 {
    s.iter()
        .flat_map(|r| {
            [
                r.cross_track_error_max_p95_m,
                r.cross_track_error_max_mean_m,
            ]
        })
        .flatten()
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(0.05 / 1.15)
        * 1.15
}

/// Horizontal offsets [m] of `n` worlds' points and bars at one radius, so bars at the same
/// radius do not overlap: symmetric about 0, `gap` apart.
pub fn dodge_offsets(n: usize, gap: f64) -> Vec<f64> {
    (0..n)
        .map(|k| (k as f64 - (n as f64 - 1.0) / 2.0) * gap)
        .collect()
}

/// The smallest spacing of the studied radii [m] (the whole range for one radius).
fn radius_step(radii: &[f64], range: f64) -> f64 {
    let mut r: Vec<f64> = radii.iter().copied().filter(|v| v.is_finite()).collect();
    r.sort_by(f64::total_cmp);
    r.dedup();
    r.windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 1e-9)
        .fold(range, f64::min)
}

/// Width of the legend column right of the panels [px].
const LEGEND_W: u32 = 300;

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    m: &Manifest,
    s: &[SummaryRow],
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let mut xs: Vec<f64> = m.radii.clone();
    for w in &m.worlds {
        xs.push(w.ego_width / 2.0);
        xs.push(w.ego_width);
    }
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let pad = ((hi - lo) * 0.06).max(0.05);
    let (x0, x1) = (lo - pad, hi + pad);
    // bars of different worlds at one radius sit side by side, within a third of the step
    let n_worlds = m.worlds.len().max(1);
    let step = radius_step(&m.radii, (x1 - x0) / 2.0);
    let gap = (step / 3.0 / n_worlds as f64).min((x1 - x0) * 0.012);
    let offsets = dodge_offsets(n_worlds, gap);
    let title = format!(
        "Safety-radius study: {} per radius, planner {}, disturbances {}",
        crate::io::text::count(m.seeds, "seed", "seeds"),
        m.planner.as_deref().unwrap_or("(each world's)"),
        m.disturbance.name()
    );
    let root = root.titled(&title, ("sans-serif", 20)).map_err(e)?;
    let (w_px, _) = root.dim_in_pixel();
    let (plots, legend) = root.split_horizontally(w_px.saturating_sub(LEGEND_W));
    let (top, bottom) = plots.split_vertically(plots.dim_in_pixel().1 / 2);
    let mut widths: Vec<f64> = m.worlds.iter().map(|w| w.ego_width).collect();
    widths.sort_by(f64::total_cmp);
    widths.dedup();
    let half_c = RGBColor(0x9e, 0x9e, 0x9e);
    let paper_c = RGBColor(0x42, 0x42, 0x42);
    let panels: [(&DrawingArea<DB, Shift>, &str, f64); 2] = [
        (&top, "incident rate (Wilson 95 %)", incident_axis_max(s)),
        (
            &bottom,
            "max cross-track error [m] (mean, p5–p95)",
            error_axis_max(s),
        ),
    ];
    for (pi, (area, ylabel, ymax)) in panels.into_iter().enumerate() {
        let mut ch = ChartBuilder::on(area)
            .margin(12)
            .margin_top(22)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, 0.0..ymax)
            .map_err(e)?;
        ch.configure_mesh()
            .x_desc("safety radius r_s [m]")
            .y_desc(ylabel)
            .label_style(("sans-serif", 13))
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(0xe0, 0xe0, 0xe0))
            .draw()
            .map_err(e)?;
        // r_s = w/2 and r_s = w marks (one pair per distinct ego width), labelled above
        for &w in &widths {
            for (x, label, c) in [
                (w / 2.0, format!("w/2 = {:.2} m", w / 2.0), half_c),
                (w, format!("w = {w:.2} m (paper)"), paper_c),
            ] {
                ch.draw_series(std::iter::once(PathElement::new(
                    vec![(x, 0.0), (x, ymax)],
                    c.stroke_width(1),
                )))
                .map_err(e)?;
                // backend pixels → the panel's own pixels
                let pos = ch.backend_coord(&(x, ymax));
                let base = area.get_base_pixel();
                area.draw(&Text::new(
                    label,
                    (pos.0 - base.0 + 4, pos.1 - base.1 - 16),
                    ("sans-serif", 12).into_font().color(&c),
                ))
                .map_err(e)?;
            }
        }
        let cap = gap * 0.35;
        for (wi, w) in m.worlds.iter().enumerate() {
            let c = COLOURS[wi % COLOURS.len()];
            let dx = offsets[wi];
            let rows: Vec<&SummaryRow> = s.iter().filter(|r| r.world == w.name).collect();
            let pts: Vec<(f64, f64, f64, f64)> = rows
                .iter()
                .filter_map(|r| {
                    if pi == 0 {
                        Some((
                            r.safety_radius_m + dx,
                            r.incident_rate,
                            r.incident_rate_lo95,
                            r.incident_rate_hi95,
                        ))
                    } else {
                        // a radius without a finite cross-track error is left out
                        Some((
                            r.safety_radius_m + dx,
                            r.cross_track_error_max_mean_m?,
                            r.cross_track_error_max_p5_m?,
                            r.cross_track_error_max_p95_m?,
                        ))
                    }
                })
                .collect();
            for &(x, _, lo, hi) in &pts {
                ch.draw_series([
                    PathElement::new(vec![(x, lo), (x, hi)], c.stroke_width(1)),
                    PathElement::new(vec![(x - cap, lo), (x + cap, lo)], c.stroke_width(1)),
                    PathElement::new(vec![(x - cap, hi), (x + cap, hi)], c.stroke_width(1)),
                ])
                .map_err(e)?;
            }
            ch.draw_series(LineSeries::new(
                pts.iter().map(|p| (p.0, p.1)),
                c.stroke_width(2),
            ))
            .map_err(e)?;
            ch.draw_series(pts.iter().map(|p| Circle::new((p.0, p.1), 3, c.filled())))
                .map_err(e)?;
        }
    }
    // one legend for both panels, outside the data
    let font = ("sans-serif", 13).into_font();
    let mut y = 40;
    legend
        .draw(&Text::new(
            "Legend",
            (12, y - 20),
            font.clone().style(FontStyle::Bold),
        ))
        .map_err(e)?;
    for (wi, w) in m.worlds.iter().enumerate() {
        let c = COLOURS[wi % COLOURS.len()];
        legend
            .draw(&PathElement::new(vec![(12, y), (36, y)], c.stroke_width(2)))
            .map_err(e)?;
        legend
            .draw(&Circle::new((24, y), 3, c.filled()))
            .map_err(e)?;
        legend
            .draw(&Text::new(w.name.clone(), (44, y - 7), font.clone()))
            .map_err(e)?;
        y += 22;
    }
    for (label, c) in [
        ("r_s = w/2 (zero margin)", half_c),
        ("r_s = w (the paper's)", paper_c),
    ] {
        legend
            .draw(&PathElement::new(
                vec![(24, y - 8), (24, y + 8)],
                c.stroke_width(1),
            ))
            .map_err(e)?;
        legend
            .draw(&Text::new(label, (44, y - 7), font.clone()))
            .map_err(e)?;
        y += 22;
    }
    for note in [
        "bars: top Wilson 95 % interval,",
        "bottom p5–p95 over episodes;",
        "worlds side by side at each r_s",
    ] {
        legend
            .draw(&Text::new(
                note,
                (12, y - 7),
                ("sans-serif", 12).into_font().color(&paper_c),
            ))
            .map_err(e)?;
        y += 18;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Writes `safety_radius.svg` and `safety_radius.png` into `dir` (each through a temporary
/// file and a rename).
pub fn safety_radius_plot(dir: &Path, m: &Manifest, s: &[SummaryRow]) -> Result<(), StudyError> {
    register_font();
    let size = (1180u32, 820u32);
    let svg_path = dir.join("safety_radius.svg");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(root, m, s).map_err(|msg| StudyError::Plot {
            path: svg_path.display().to_string(),
            msg,
        })?;
    }
    crate::io::atomic::write_atomic(&svg_path, svg.as_bytes())?;
    let png_path = dir.join("safety_radius.png");
    let tmp = crate::io::atomic::temp_sibling(&png_path)?;
    if let Err(msg) = draw(BitMapBackend::new(&tmp, size).into_drawing_area(), m, s) {
        let _ = std::fs::remove_file(&tmp);
        return Err(StudyError::Plot {
            path: png_path.display().to_string(),
            msg,
        });
    }
    crate::io::atomic::commit(&tmp, &png_path)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(rate: f64, hi: f64) -> SummaryRow {
        SummaryRow {
            incident_rate: rate,
            incident_rate_hi95: hi,
            ..SummaryRow::default()
        }
    }

    #[test]
    fn the_incident_axis_fits_the_data_with_headroom() {
        let rows = [row(0.05, 0.24), row(0.37, 0.32), row(0.0, 0.16)];
        let top = incident_axis_max(&rows);
        // holds every point and bar, with at most 15 % headroom above the largest
        assert!((0.37..=0.37 * 1.15 + 1e-12).contains(&top), "{top}");
        // all zero: a small axis, not 1
        assert!((incident_axis_max(&[row(0.0, 0.0)]) - 0.05).abs() < 1e-12);
        // never above 1.05
        assert!(incident_axis_max(&[row(1.0, 1.0)]) <= 1.05);
    }

    #[test]
    fn bars_at_one_radius_are_dodged_apart() {
        let d = dodge_offsets(3, 0.02);
        assert_eq!(d.len(), 3);
        assert!((d[0] + d[2]).abs() < 1e-12 && d[1].abs() < 1e-12);
        assert!(d.windows(2).all(|w| (w[1] - w[0] - 0.02).abs() < 1e-12));
        assert_eq!(dodge_offsets(1, 0.02), vec![0.0]);
        assert!((radius_step(&[0.9, 1.2, 1.5, 2.1], 9.0) - 0.3).abs() < 1e-9);
    }
}
