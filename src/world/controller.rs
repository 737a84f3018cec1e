//! The world file's `controller` section: which controller drives the agent, with its
//! parameters (`{"kind": "cavf"}` by default, so every world file without the section runs the
//! CAVF unchanged).
//!
//! ```json
//! "controller": { "kind": "cbf", "alpha": 2.0 }
//! ```
//!
//! Kinds: `cavf` (no parameters here: the CAVF takes the `field` and `control` sections),
//! `nominal` (`kp`, `kv`), `modulation` (`rho`, `k_f`, `tracking_gain`, `tail_effect`,
//! `time_step`), `cbf` (`kp`, `kv`, `alpha`, `horizon`, `slack_penalty`), `apf` (`kp`, `kv`, `eta_scale`, `rho0`, `a_max`, `max_force`),
//! `orca` (`k_f`, `k_v`, `time_horizon`, `wall_time_horizon`, `max_speed`, `perturbation`,
//! `time_step`; 2D only).
//! Every parameter is optional, with the default of `docs/controllers.md`; unknown keys are
//! errors. The section is [`ControllerParams`], the registry's serde-tagged type
//! (`src/controllers/params.rs`).

use crate::controllers::ControllerParams;

impl crate::world::AnyWorld {
    /// The world with its controller replaced by `params` (e.g. `--controller KIND` with that
    /// kind's defaults).
    pub fn with_controller(mut self, params: ControllerParams) -> Self {
        match &mut self {
            crate::world::AnyWorld::Two(w) => w.controller = params,
            crate::world::AnyWorld::Three(w) => w.controller = params,
        }
        self
    }

    /// The world's controller and its parameters.
    pub fn controller(&self) -> ControllerParams {
        match self {
            crate::world::AnyWorld::Two(w) => w.controller,
            crate::world::AnyWorld::Three(w) => w.controller,
        }
    }
}
