//! # prrtc
//!
//! A simulator for online motion planning of autonomous vehicles with the planner in the
//! loop, implementing Patel & Eskandarian, *Probabilistic RRT Connect with intermediate goal
//! selection for online planning of autonomous vehicles* (pRRT-Connect, "prrtc").
//!
//! Module map (dependencies point one way):
//! `study → sim → {planning, tracking, vehicle, world}`; only [`sim`] names rapier2d.
#![warn(missing_docs)]

pub mod episode;
pub mod geometry;
pub mod io;
pub mod path;
pub mod planning;
pub mod render;
pub mod sim;
pub mod stats;
pub mod study;
pub mod tracking;
pub mod vehicle;
pub mod world;
