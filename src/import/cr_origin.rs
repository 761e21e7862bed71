//! Where the items of an imported world came from in the scenario file, so that a world
//! that does not load is reported at the scenario's line:column (the generated RON is
//! never written then, and its positions would point nowhere).

use super::ImportError;
use super::cr_model::At;
use crate::world::WorldError;

/// One item's source element: where it is, and what it is (e.g. `obstacle 12`).
#[derive(Debug, Clone)]
pub(crate) struct Origin {
    pub at: At,
    pub what: String,
}

/// The source elements of an imported world's start, destination, obstacles and road
/// pieces (in the world's order).
#[derive(Debug, Clone)]
pub(crate) struct Origins {
    pub start: Origin,
    pub destination: Origin,
    pub obstacles: Vec<Origin>,
    pub roads: Vec<Origin>,
}

impl Origins {
    /// The source element of a world field path such as `start.heading`,
    /// `obstacles[2] "car-7": kind.width` or `roads[5]`.
    fn of_field(&self, field: &str) -> Option<&Origin> {
        let index = |rest: &str| -> Option<usize> { rest.split(']').next()?.parse().ok() };
        let top = |name: &str| {
            field == name
                || field.starts_with(&format!("{name}."))
                || field.starts_with(&format!("{name}:"))
        };
        if top("start") {
            Some(&self.start)
        } else if top("destination") {
            Some(&self.destination)
        } else if let Some(rest) = field.strip_prefix("obstacles[") {
            self.obstacles.get(index(rest)?)
        } else if let Some(rest) = field.strip_prefix("roads[") {
            self.roads.get(index(rest)?)
        } else {
            None
        }
    }

    /// The import error of a world that does not load: at the scenario element the failing
    /// field came from when there is one, else the loader's error as it is.
    pub(crate) fn world_error(&self, file: &str, e: WorldError) -> ImportError {
        if let WorldError::Invalid { field, message, .. } = &e
            && let Some(o) = self.of_field(field)
        {
            return ImportError::Located {
                file: file.into(),
                line: o.at.0,
                col: o.at.1,
                message: format!(
                    "{}: the imported world does not load: {field}: {message}",
                    o.what
                ),
            };
        }
        ImportError::World {
            file: file.into(),
            cause: Box::new(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(line: u32, what: &str) -> Origin {
        Origin {
            at: (line, 1),
            what: what.into(),
        }
    }

    #[test]
    fn fields_map_to_their_source_elements() {
        let origins = Origins {
            start: o(10, "initial state"),
            destination: o(20, "goal state"),
            obstacles: vec![o(30, "obstacle 3"), o(31, "obstacle 4")],
            roads: vec![o(40, "lanelet 1")],
        };
        let line = |f: &str| origins.of_field(f).map(|o| o.at.0);
        assert_eq!(line("start"), Some(10));
        assert_eq!(line("start.heading"), Some(10));
        assert_eq!(line("destination"), Some(20));
        assert_eq!(line("destination.tolerance"), Some(20));
        assert_eq!(line("obstacles[1] \"car-4\": kind.width"), Some(31));
        assert_eq!(line("obstacles[2] \"x\": pose"), None);
        assert_eq!(line("roads[0]"), Some(40));
        assert_eq!(line("bounds"), None);
        assert_eq!(line("starting"), None);
    }
}
