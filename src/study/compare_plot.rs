//! `compare --plot FILE.svg`: the distributions of a planner comparison, Planner Arena style:
//! one panel per measure (sampling iterations and path length over the solved runs,
//! planning time over all runs), one box per planner (quartiles, median line, whiskers to
//! the furthest run within 1.5 IQR, runs beyond as dots) and beside it the mean (◆) with its
//! 95 % confidence interval (the seeded bootstrap of [`crate::stats::bootstrap_mean_ci95`],
//! the interval `compare --json` reports as `mean_iterations_ci95`). The legend and notes lie
//! below the panels, outside the data.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::compare::Comparison;
use super::manifest::StudyError;
use crate::io::ompl::RunRecord;
use crate::planning::PlanStatus;
use crate::stats::{bootstrap_mean_ci95, percentile};

/// Planner colours (colour-blind safe, no red).
const COLOURS: [RGBColor; 6] = [
    RGBColor(0x00, 0x72, 0xb2),
    RGBColor(0xe6, 0x9f, 0x00),
    RGBColor(0x00, 0x9e, 0x73),
    RGBColor(0xcc, 0x79, 0xa7),
    RGBColor(0x56, 0xb4, 0xe9),
    RGBColor(0x6a, 0x3d, 0x9a),
];

/// Fill opacity of a box (also how a test finds the boxes in the SVG).
pub const BOX_OPACITY: f64 = 0.35;

/// The five-number summary of a box plot and the mean with its 95 % interval.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxStats {
    /// Lower whisker: the smallest value ≥ Q1 − 1.5 IQR.
    pub lo: f64,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Upper whisker: the largest value ≤ Q3 + 1.5 IQR.
    pub hi: f64,
    /// Values beyond the whiskers.
    pub outliers: Vec<f64>,
    /// Mean.
    pub mean: f64,
    /// 95 % confidence interval of the mean (bootstrap).
    pub ci95: [f64; 2],
}

impl BoxStats {
    /// The statistics of the finite values of `v`; `None` when there are none.
    pub fn of(v: &[f64]) -> Option<BoxStats> {
        let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        if s.is_empty() {
            return None;
        }
        s.sort_by(f64::total_cmp);
        let (q1, median, q3) = (
            percentile(&s, 0.25),
            percentile(&s, 0.5),
            percentile(&s, 0.75),
        );
        let iqr = q3 - q1;
        let (fl, fh) = (q1 - 1.5 * iqr, q3 + 1.5 * iqr);
        let inside: Vec<f64> = s.iter().copied().filter(|x| *x >= fl && *x <= fh).collect();
        let lo = inside.first().copied().unwrap_or(q1);
        let hi = inside.last().copied().unwrap_or(q3);
        let outliers = s.iter().copied().filter(|x| *x < fl || *x > fh).collect();
        let mean = s.iter().sum::<f64>() / s.len() as f64;
        let ci95 = bootstrap_mean_ci95(&s).unwrap_or([mean, mean]);
        Some(BoxStats {
            lo,
            q1,
            median,
            q3,
            hi,
            outliers,
            mean,
            ci95,
        })
    }
}

/// One panel: its axis label and per planner the values (`None`: no run to show).
struct Panel {
    label: &'static str,
    /// The axis starts at 0 (counts, times) rather than near the data (lengths).
    from_zero: bool,
    stats: Vec<Option<BoxStats>>,
}

fn panels(records: &[Vec<RunRecord>]) -> Vec<Panel> {
    let solved = |r: &&RunRecord| r.status == PlanStatus::Solved;
    let of = |f: &dyn Fn(&[RunRecord]) -> Vec<f64>| -> Vec<Option<BoxStats>> {
        records.iter().map(|r| BoxStats::of(&f(r))).collect()
    };
    vec![
        Panel {
            label: "sampling iterations (solved runs)",
            from_zero: true,
            stats: of(&|r| {
                r.iter()
                    .filter(solved)
                    .map(|x| x.iterations as f64)
                    .collect()
            }),
        },
        Panel {
            label: "planning time [ms] (all runs)",
            from_zero: true,
            stats: of(&|r| r.iter().map(|x| x.time_s * 1000.0).collect()),
        },
        Panel {
            label: "path length [m] (solved runs)",
            from_zero: false,
            stats: of(&|r| r.iter().filter_map(|x| x.path_length_m).collect()),
        },
    ]
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    c: &Comparison,
    records: &[Vec<RunRecord>],
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let title = format!(
        "Planner comparison on {}: {} per planner ({})",
        c.world,
        crate::io::text::count(c.runs, "run", "runs"),
        crate::io::text::seed_range(c.runs)
    );
    let root = root.titled(&title, ("sans-serif", 20)).map_err(e)?;
    let (_, h) = root.dim_in_pixel();
    let (top, notes) = root.split_vertically(h.saturating_sub(70));
    let ps = panels(records);
    let areas = top.split_evenly((1, ps.len()));
    let n = c.planners.len();
    let names: Vec<(String, String)> = c
        .planners
        .iter()
        .map(|r| {
            (
                r.planner.clone(),
                format!("({:.0}% solved)", r.success_rate * 100.0),
            )
        })
        .collect();
    for (area, p) in areas.iter().zip(&ps) {
        // the data range: whiskers, confidence intervals and outliers of every box
        let (ymin_data, ymax) = p
            .stats
            .iter()
            .flatten()
            .flat_map(|b| {
                b.outliers
                    .iter()
                    .copied()
                    .chain([b.lo, b.hi, b.ci95[0], b.ci95[1]])
            })
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        let (ymin, ymax) = if p.from_zero || !ymin_data.is_finite() {
            (0.0, if ymax > 0.0 { ymax * 1.1 } else { 1.0 })
        } else {
            let pad = ((ymax - ymin_data) * 0.1).max(ymax.abs() * 0.01).max(1e-3);
            ((ymin_data - pad).max(0.0), ymax + pad)
        };
        let mut ch = ChartBuilder::on(area)
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(62)
            .build_cartesian_2d(-0.6f64..(n as f64 - 0.4), ymin..ymax)
            .map_err(e)?;
        ch.configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(0xe0, 0xe0, 0xe0))
            .x_labels(0)
            .y_label_formatter(&|v: &f64| {
                if (ymax - ymin) >= 20.0 {
                    format!("{v:.0}")
                } else {
                    format!("{v:.1}")
                }
            })
            .y_desc(p.label)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(e)?;
        for (k, b) in p.stats.iter().enumerate() {
            let col = COLOURS[k % COLOURS.len()];
            let x = k as f64;
            // planner name and success rate under its box
            let px = ch.backend_coord(&(x, ymin));
            let (ax, ay) = area.get_base_pixel();
            for (line, (text, size)) in [(&names[k].0, 13), (&names[k].1, 11)]
                .into_iter()
                .enumerate()
            {
                let style = ("sans-serif", size).into_font().into_text_style(area).pos(
                    plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Top,
                    ),
                );
                area.draw(&Text::new(
                    text.clone(),
                    (px.0 - ax, px.1 - ay + 8 + 16 * line as i32),
                    style,
                ))
                .map_err(e)?;
            }
            let Some(b) = b else { continue };
            let (bl, br) = (x - 0.28, x + 0.08);
            ch.draw_series([
                Rectangle::new([(bl, b.q1), (br, b.q3)], col.mix(BOX_OPACITY).filled()),
                Rectangle::new([(bl, b.q1), (br, b.q3)], col.stroke_width(1)),
            ])
            .map_err(e)?;
            let wx = (bl + br) / 2.0;
            ch.draw_series([
                PathElement::new(vec![(bl, b.median), (br, b.median)], BLACK.stroke_width(2)),
                PathElement::new(vec![(wx, b.q3), (wx, b.hi)], col.stroke_width(1)),
                PathElement::new(vec![(wx, b.q1), (wx, b.lo)], col.stroke_width(1)),
                PathElement::new(
                    vec![(wx - 0.06, b.hi), (wx + 0.06, b.hi)],
                    col.stroke_width(1),
                ),
                PathElement::new(
                    vec![(wx - 0.06, b.lo), (wx + 0.06, b.lo)],
                    col.stroke_width(1),
                ),
            ])
            .map_err(e)?;
            ch.draw_series(
                b.outliers
                    .iter()
                    .map(|&v| Circle::new((wx, v), 2, col.stroke_width(1))),
            )
            .map_err(e)?;
            // the mean and its 95 % interval, right of the box
            let mx = x + 0.2;
            ch.draw_series([
                PathElement::new(
                    vec![(mx, b.ci95[0]), (mx, b.ci95[1])],
                    BLACK.stroke_width(2),
                ),
                PathElement::new(
                    vec![(mx - 0.05, b.ci95[0]), (mx + 0.05, b.ci95[0])],
                    BLACK.stroke_width(2),
                ),
                PathElement::new(
                    vec![(mx - 0.05, b.ci95[1]), (mx + 0.05, b.ci95[1])],
                    BLACK.stroke_width(2),
                ),
            ])
            .map_err(e)?;
            let m = ch.backend_coord(&(mx, b.mean));
            let (ax, ay) = area.get_base_pixel();
            let (cx, cy) = (m.0 - ax, m.1 - ay);
            area.draw(&Polygon::new(
                vec![(cx, cy - 5), (cx + 5, cy), (cx, cy + 5), (cx - 5, cy)],
                col.filled(),
            ))
            .map_err(e)?;
            area.draw(&PathElement::new(
                vec![
                    (cx, cy - 5),
                    (cx + 5, cy),
                    (cx, cy + 5),
                    (cx - 5, cy),
                    (cx, cy - 5),
                ],
                BLACK.stroke_width(1),
            ))
            .map_err(e)?;
        }
    }
    let grey = RGBColor(0x42, 0x42, 0x42);
    for (i, line) in [
        "box: quartiles and median (black line); whiskers: furthest run within 1.5 IQR; circles: runs beyond",
        "◆ with black bar: mean and its 95 % confidence interval (seeded bootstrap, as mean_iterations_ci95 in compare --json)",
    ]
    .iter()
    .enumerate()
    {
        notes
            .draw(&Text::new(
                *line,
                (20, 10 + 22 * i as i32),
                ("sans-serif", 13).into_font().color(&grey),
            ))
            .map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// The comparison plot as an SVG document (`records` in the order of `c.planners`).
pub fn compare_plot_svg(c: &Comparison, records: &[Vec<RunRecord>]) -> Result<String, StudyError> {
    super::plot::register_font();
    let width = (330 * c.planners.len().max(2) as u32 + 200).clamp(900, 1800);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, 560)).into_drawing_area();
        draw(root, c, records).map_err(|msg| StudyError::Plot {
            path: "compare plot".into(),
            msg,
        })?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::Registry;
    use crate::world::World;

    #[test]
    fn box_statistics_follow_tukey() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 100.0];
        let b = BoxStats::of(&v).unwrap();
        assert_eq!((b.q1, b.median, b.q3), (3.0, 5.0, 7.0));
        assert_eq!((b.lo, b.hi), (1.0, 8.0));
        assert_eq!(b.outliers, vec![100.0]);
        assert!(b.ci95[0] < b.mean && b.mean < b.ci95[1]);
        assert_eq!(BoxStats::of(&[f64::NAN]), None);
    }

    #[test]
    fn the_plot_is_an_svg_with_one_box_per_planner_and_panel() {
        let w = World::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/worlds/one_lane_left_turn.ron"
        ))
        .unwrap();
        let reg = Registry::builtin();
        let specs = vec![reg.resolve("prrt").unwrap(), reg.resolve("prrtc").unwrap()];
        let problem = w.problem_at_start();
        let (c, records) = super::super::compare::compare_with_runs(&w, &problem, &specs, 4);
        let svg = compare_plot_svg(&c, &records).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("xmlns=\"http://www.w3.org/2000/svg\""));
        // one filled box per planner in each of the three panels (every run here solves)
        assert!(c.planners.iter().all(|r| r.success_rate == 1.0));
        let boxes = svg.matches(&format!("opacity=\"{BOX_OPACITY}\"")).count();
        assert_eq!(boxes, 3 * specs.len(), "{boxes} boxes");
        for name in ["\nprrt\n", "\nprrtc\n", "(100% solved)"] {
            assert!(svg.contains(name), "{name} missing");
        }
        assert!(svg.contains("sampling iterations") && svg.contains("planning time [ms]"));
        // the bootstrap mean interval drawn is the one compare reports
        let b = BoxStats::of(
            &records[0]
                .iter()
                .map(|r| r.iterations as f64)
                .collect::<Vec<_>>(),
        )
        .unwrap();
        let ci = c.planners[0].mean_iterations_ci95.unwrap();
        assert_eq!(b.ci95, ci);
    }
}
