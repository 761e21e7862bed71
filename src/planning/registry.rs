//! Planners by name: the registry `--planner NAME` resolves through, and the handle
//! ([`PlannerSpec`]) that episodes, comparisons and studies take, so a planner written
//! outside the crate runs wherever a built-in one does.

use std::sync::Arc;

use super::hybrid_astar::{HybridAStar, HybridAStarParams};
use super::params::{PlannerConfig, PlannerKind};
use super::planner::Planner;
use super::prrtc::{Prrtc, PrrtcParams};
use super::rrt::{Rrt, RrtParams};
use super::rrt_connect::{RrtConnect, RrtConnectParams};

/// Builds a planner from the world's planner parameters.
pub type PlannerFactory = Arc<dyn Fn(&PlannerConfig) -> Box<dyn Planner> + Send + Sync>;

/// A named planner factory: what `--planner NAME` resolves to.
#[derive(Clone)]
pub struct PlannerSpec {
    name: String,
    factory: PlannerFactory,
}

impl std::fmt::Debug for PlannerSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PlannerSpec({})", self.name)
    }
}

impl PartialEq for PlannerSpec {
    /// Planners are known by name (a registry holds one planner per name).
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl PlannerSpec {
    /// A planner named `name` built by `factory`.
    pub fn new(
        name: impl Into<String>,
        factory: impl Fn(&PlannerConfig) -> Box<dyn Planner> + Send + Sync + 'static,
    ) -> Self {
        PlannerSpec {
            name: name.into(),
            factory: Arc::new(factory),
        }
    }

    /// The name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// A new planner instance with the given parameters.
    pub fn build(&self, config: &PlannerConfig) -> Box<dyn Planner> {
        (self.factory)(config)
    }
}

impl From<PlannerKind> for PlannerSpec {
    /// The built-in planner of a kind.
    fn from(kind: PlannerKind) -> Self {
        match kind {
            PlannerKind::Rrt => PlannerSpec::new("rrt", |_| {
                Box::new(Rrt::new(RrtParams::RRT)) as Box<dyn Planner>
            }),
            PlannerKind::Prrt => PlannerSpec::new("prrt", |_| {
                Box::new(Rrt::new(RrtParams::PRRT)) as Box<dyn Planner>
            }),
            PlannerKind::RrtConnect => PlannerSpec::new("rrt-connect", |c| {
                Box::new(RrtConnect::new(RrtConnectParams::from_config(c))) as Box<dyn Planner>
            }),
            PlannerKind::Prrtc => PlannerSpec::new("prrtc", |c| {
                Box::new(Prrtc::new(PrrtcParams::from_config(c))) as Box<dyn Planner>
            }),
        }
    }
}

impl From<&PlannerSpec> for PlannerSpec {
    fn from(spec: &PlannerSpec) -> Self {
        spec.clone()
    }
}

/// Errors of the registry.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RegistryError {
    /// No planner of that name.
    #[error("unknown planner {name:?}; expected one of {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The registered names, comma-separated.
        known: String,
    },
    /// A planner of that name is registered already.
    #[error("a planner named '{0}' is registered already")]
    Duplicate(String),
}

/// Planners by name, in registration order.
#[derive(Debug, Clone)]
pub struct Registry {
    specs: Vec<PlannerSpec>,
}

impl Default for Registry {
    /// The built-in planners ([`Registry::builtin`]).
    fn default() -> Self {
        Self::builtin()
    }
}

impl Registry {
    /// An empty registry.
    pub fn empty() -> Self {
        Registry { specs: Vec::new() }
    }

    /// The built-in planners: rrt, prrt, rrt-connect, prrtc (the [`PlannerKind`]s a world
    /// file can name), then hybrid-astar.
    pub fn builtin() -> Self {
        let mut specs: Vec<PlannerSpec> = PlannerKind::ALL
            .into_iter()
            .map(PlannerSpec::from)
            .collect();
        specs.push(PlannerSpec::new("hybrid-astar", |c| {
            Box::new(HybridAStar::new(HybridAStarParams::from_config(c))) as Box<dyn Planner>
        }));
        Registry { specs }
    }

    /// Adds a planner; its name must be new.
    pub fn register(&mut self, spec: PlannerSpec) -> Result<(), RegistryError> {
        if self.get(spec.name()).is_some() {
            return Err(RegistryError::Duplicate(spec.name().to_string()));
        }
        self.specs.push(spec);
        Ok(())
    }

    /// The planner named `name`.
    pub fn get(&self, name: &str) -> Option<&PlannerSpec> {
        self.specs.iter().find(|s| s.name() == name)
    }

    /// The planner named `name`, or an error listing the known names.
    pub fn resolve(&self, name: &str) -> Result<PlannerSpec, RegistryError> {
        self.get(name)
            .cloned()
            .ok_or_else(|| RegistryError::Unknown {
                name: name.to_string(),
                known: self.names().join(", "),
            })
    }

    /// Every registered name, in order.
    pub fn names(&self) -> Vec<&str> {
        self.specs.iter().map(|s| s.name()).collect()
    }

    /// Every planner, in order.
    pub fn specs(&self) -> &[PlannerSpec] {
        &self.specs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_builtins_and_refuses_unknown_and_duplicate_names() {
        let mut r = Registry::builtin();
        assert_eq!(
            r.names(),
            ["rrt", "prrt", "rrt-connect", "prrtc", "hybrid-astar"]
        );
        let c = PlannerConfig::default();
        for n in r.names() {
            assert_eq!(r.resolve(n).unwrap().build(&c).name(), n);
        }
        let e = r.resolve("bogus").unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown planner \"bogus\"; expected one of rrt, prrt, rrt-connect, prrtc, hybrid-astar"
        );
        assert_eq!(
            PlannerSpec::from(PlannerKind::Prrtc),
            r.resolve("prrtc").unwrap()
        );
        assert_eq!(
            r.register(PlannerKind::Rrt.into()),
            Err(RegistryError::Duplicate("rrt".into()))
        );
    }
}
