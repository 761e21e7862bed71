//! Importers of third-party scenario formats into prrtc worlds. The RON world stays the one
//! source of truth: an importer writes RON text (with a header comment naming its source and
//! licence), checked by loading it as [`crate::world::World`] before anyone writes it.
//!
//! - [`commonroad`]: CommonRoad XML scenarios (TUM; format 2020a, and 2018b's obstacles),
//!   see `docs/commonroad.md`.

pub mod commonroad;
mod cr_build;
mod cr_model;
mod cr_obstacles;
mod cr_origin;
mod cr_parse;
mod cr_polygon;
mod emit;
mod xml;

use crate::world::WorldError;

/// Largest scenario file accepted [bytes] (recorded highway scenarios run to a few MiB).
pub const MAX_SCENARIO_BYTES: u64 = 64 * 1024 * 1024;

/// Why a scenario could not be imported.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The file could not be read.
    #[error("{file}: cannot read: {cause}")]
    Io {
        /// File name.
        file: String,
        /// Cause.
        cause: std::io::Error,
    },
    /// The file is larger than [`MAX_SCENARIO_BYTES`].
    #[error("{file}: file is over the {MAX_SCENARIO_BYTES}-byte (64 MiB) limit for scenarios")]
    TooLarge {
        /// File name.
        file: String,
    },
    /// Malformed XML, or an element or value the format does not allow, with its position.
    #[error("{file}:{line}:{col}: {message}")]
    Located {
        /// File name.
        file: String,
        /// Line, from 1.
        line: u32,
        /// Column, from 1.
        col: u32,
        /// What is wrong.
        message: String,
    },
    /// A problem of the scenario as a whole (no planning problem, an unknown id, ...).
    #[error("{file}: {message}")]
    Scenario {
        /// File name.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// The imported world does not load (the message is the loader's).
    #[error("{file}: the imported world does not load: {cause}")]
    World {
        /// File name.
        file: String,
        /// The loader's error.
        cause: Box<WorldError>,
    },
}
