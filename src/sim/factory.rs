//! A user's controller, as the testbed builds it for every run (`vcz::Testbed`).

use super::SimError;
use crate::control::Controller;
use crate::world::World;

/// What builds a user's controller from the world it will drive.
pub type MakeController =
    dyn Fn(&World) -> Result<Box<dyn Controller>, String> + Send + Sync + 'static;

/// A user's controller, built afresh for every run (campaign episodes run on several threads,
/// and a controller may keep state), under a name that summaries and campaigns carry.
///
/// The closure gets the [`World`] so that it can read the target and the `[controller]`
/// section, as the built-in controllers do. It must not read `world.plant` or the obstacles'
/// true shapes: the testbed cannot stop it, but a controller that does is no longer tested on
/// an unknown system (the wall of `src/control/`).
#[derive(Clone)]
pub struct ControllerFactory {
    name: String,
    make: std::sync::Arc<MakeController>,
}

impl ControllerFactory {
    /// A factory named `name` (it appears as the summary's `controller`).
    pub fn new(
        name: impl Into<String>,
        make: impl Fn(&World) -> Result<Box<dyn Controller>, String> + Send + Sync + 'static,
    ) -> ControllerFactory {
        ControllerFactory {
            name: name.into(),
            make: std::sync::Arc::new(make),
        }
    }

    /// The name summaries carry.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// A fresh controller for `world`.
    pub fn build(&self, world: &World) -> Result<Box<dyn Controller>, SimError> {
        (self.make)(world).map_err(|message| SimError::Controller {
            name: self.name.clone(),
            message,
        })
    }
}

impl std::fmt::Debug for ControllerFactory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControllerFactory")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}
