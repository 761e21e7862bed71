//! Studies: planner comparisons, episodes, sweeps, and the pictures that go with them.

pub mod closed_loop;
pub mod compare;
pub mod csvio;
pub mod figures;
pub mod ompl;
pub mod output;
pub mod plot;
pub mod replay;
pub mod sweep;
