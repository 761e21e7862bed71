//! Studies: planner comparisons, episodes, sweeps, and the pictures that go with them.

pub mod compare;
pub mod episode;
pub mod figures;
pub mod output;
pub mod replay;
