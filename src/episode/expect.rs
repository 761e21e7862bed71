//! A world's `expect` section evaluated against an episode summary.

use serde::Serialize;

use super::types::Summary;
use crate::world::World;

/// One evaluated expectation of a world's `expect` section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExpectationResult {
    /// What was expected, e.g. `outcome == reached`.
    pub expectation: String,
    /// What was measured.
    pub measured: String,
    /// Whether it holds.
    pub pass: bool,
}

/// Evaluates the world's `expect` section against a summary (empty without one).
pub fn check_expectations(world: &World, s: &Summary) -> Vec<ExpectationResult> {
    let Some(x) = &world.spec.expect else {
        return Vec::new();
    };
    let mut out = Vec::new();
    if let Some(o) = &x.outcome {
        out.push(ExpectationResult {
            expectation: format!("outcome == {o}"),
            measured: s.outcome.name().into(),
            pass: s.outcome.name() == o,
        });
    }
    if let Some(m) = x.max_cross_track_error {
        out.push(ExpectationResult {
            expectation: format!("cross_track_error_max_m <= {m}"),
            measured: format!("{:.3}", s.cross_track_error_max_m),
            pass: s.cross_track_error_max_m <= m,
        });
    }
    if let Some(m) = x.min_clearance {
        out.push(ExpectationResult {
            expectation: format!("min_clearance_m >= {m}"),
            // no obstacle ever in the world: the clearance is unbounded, so the bound holds
            measured: s
                .min_clearance()
                .map_or("none (no obstacle in the world)".into(), |c| {
                    format!("{c:.3}")
                }),
            pass: s.min_clearance().is_none_or(|c| c >= m),
        });
    }
    if let Some(m) = x.max_replans {
        out.push(ExpectationResult {
            expectation: format!("replans <= {m}"),
            measured: s.replans.to_string(),
            pass: s.replans <= m,
        });
    }
    if let Some(m) = x.max_time_to_goal {
        out.push(ExpectationResult {
            expectation: format!("time_to_goal_s <= {m}"),
            measured: s
                .time_to_goal_s
                .map_or("not reached".into(), |t| format!("{t:.1}")),
            pass: s.time_to_goal_s.is_some_and(|t| t <= m),
        });
    }
    out
}
