//! Studies: planner comparisons, episodes, sweeps, and the pictures that go with them.

pub mod closed_loop;
pub mod compare;
pub mod csvio;
pub mod episode;
pub mod figures;
pub mod ompl;
pub mod output;
pub mod plot;
pub mod replay;
pub mod stats;
pub mod sweep;
