//! The Rapier backends, 2D (rapier2d-f64) and 3D (rapier3d-f64), from one template.
//!
//! The agent is a dynamic body carrying a ball collider of the agent's radius (by default a
//! sensor, so that contact response is off and physics cannot hide a controller failure;
//! `--contacts` makes it solid; its mass is the agent's, given as additional mass with a
//! zero-density collider), rotations locked, no gravity, no damping. Each step it receives the
//! force `m·u` (held over the step).
//!
//! Each obstacle (walls included) is a kinematic position-based body whose next pose
//! `c(t+dt), Q(t+dt)` is set every step, with the exact [`Ellipse`](crate::oracle::ellipse::Ellipse)
//! / [`Ellipsoid`](crate::oracle::ellipsoid::Ellipsoid) support-map collider, replaced every step
//! by one with the semi-axes `s(t+dt)` when the obstacle deforms. These custom shapes answer
//! Rapier's point queries exactly (parry's generic support-map projection is wrong inside flat
//! shapes), so Rapier's intersection events are trustworthy and are compared with the oracle.
//! A polygonal collider was not used: parry drops vertices of 1000:1 ellipses and builds no
//! hull for needle ellipsoids (the walls are 1000:1).
//!
//! Rapier integrates with symplectic Euler in one substep per step (`v_{k+1} = v_k + dt·u`,
//! `x_{k+1} = x_k + dt·v_{k+1}`), so its trajectory differs from the RK4 backend's by `O(dt)`
//! (the tests bound the difference) and its in-step motion is the straight segment from `x_k`
//! to `x_{k+1}`. Rapier's default speed cap (400 m/s) is lifted.

/// Generates one backend for one dimension.
macro_rules! rapier_backend {
    ($(#[$doc:meta])* $name:ident, $rapier:ident, $d:literal, $shape:ty, $pose:path, $to_glam:path, $from_glam:path, $parts:path) => {
        $(#[$doc])*
        pub struct $name {
            world: $rapier::prelude::PhysicsWorld,
            agent: $rapier::prelude::RigidBodyHandle,
            agent_collider: $rapier::prelude::ColliderHandle,
            obstacles: Vec<(
                crate::geometry::Obstacle<$d>,
                $rapier::prelude::RigidBodyHandle,
                $rapier::prelude::ColliderHandle,
            )>,
            mass: f64,
            contacts: bool,
        }

        impl $name {
            /// A Rapier world with the agent at `state` and the obstacles at t = 0; with
            /// `contacts`, Rapier resolves agent–obstacle contacts (the agent's ball is solid
            /// instead of a sensor).
            pub fn new(
                state: &crate::sim::ode::AgentState<$d>,
                radius: f64,
                mass: f64,
                obstacles: &[(String, crate::geometry::Obstacle<$d>)],
                contacts: bool,
            ) -> Result<Self, (String, crate::oracle::OracleError)> {
                use $rapier::prelude::*;
                let mut world = PhysicsWorld::new();
                world.gravity = Vector::ZERO;
                // One solver substep per step, so that the agent's position update is the
                // straight segment `x_{k+1} = x_k + dt·v_{k+1}` that the certificate follows
                // (docs/certificate.md); and no cap on the speed (Rapier's default caps it at
                // 400 m/s, after which the body would no longer follow the control).
                world.integration_parameters.num_solver_iterations = 1;
                world.integration_parameters.normalized_max_linear_velocity = f64::MAX;
                let body = RigidBodyBuilder::dynamic()
                    .translation($to_glam(&state.position))
                    .linvel($to_glam(&state.velocity))
                    .lock_rotations()
                    .linear_damping(0.0)
                    .gravity_scale(0.0)
                    .can_sleep(false)
                    .additional_mass(mass);
                // A zero radius would make a degenerate ball: the sensor of a point agent is a
                // ball of 1e-9 (far below every tolerance of the tests).
                let collider = ColliderBuilder::ball(radius.max(1e-9))
                    .sensor(!contacts)
                    .density(0.0)
                    .active_collision_types(
                        ActiveCollisionTypes::default() | ActiveCollisionTypes::DYNAMIC_KINEMATIC,
                    );
                let (agent, agent_collider) = world.insert(body, collider);
                let mut handles = Vec::with_capacity(obstacles.len());
                for (name, obstacle) in obstacles {
                    let st = obstacle.at(0.0);
                    let (shape, pose) = <$shape>::from_state(&st).map_err(|e| (name.clone(), e))?;
                    let body = RigidBodyBuilder::kinematic_position_based().pose(pose);
                    // An absent obstacle's collider is disabled (docs/recordings.md, "Absence").
                    let collider = ColliderBuilder::new(SharedShape::new(shape))
                        .enabled(obstacle.present(0.0))
                        .active_collision_types(
                            ActiveCollisionTypes::default() | ActiveCollisionTypes::DYNAMIC_KINEMATIC,
                        );
                    let (b, c) = world.insert(body, collider);
                    handles.push((obstacle.clone(), b, c));
                }
                Ok(Self { world, agent, agent_collider, obstacles: handles, mass, contacts })
            }

            /// The pose `(c, Q)` of every obstacle's kinematic body, in the order given to
            /// [`Self::new`].
            pub fn obstacle_poses(
                &self,
            ) -> Vec<(nalgebra::SVector<f64, $d>, nalgebra::SMatrix<f64, $d, $d>)> {
                self.obstacles
                    .iter()
                    .map(|(_, body, _)| $parts(self.world.bodies[*body].position()))
                    .collect()
            }
        }

        impl crate::run::stepper::Stepper<$d> for $name {
            fn name(&self) -> &'static str {
                "rapier"
            }

            fn in_step(&self) -> crate::oracle::certificate::InStep {
                crate::oracle::certificate::InStep::Segment
            }

            fn step(
                &mut self,
                _controller: &mut dyn crate::sim::controller::Controller<$d>,
                t: f64,
                dt: f64,
                _state: &crate::sim::ode::AgentState<$d>,
                u: &nalgebra::SVector<f64, $d>,
            ) -> Result<crate::sim::ode::AgentState<$d>, crate::sim::controller::ControlError> {
                use $rapier::prelude::*;
                let next = t + dt;
                {
                    let body = &mut self.world.bodies[self.agent];
                    body.reset_forces(true);
                    body.add_force($to_glam(&(u * self.mass)), true);
                }
                for (obstacle, body, collider) in &self.obstacles {
                    let present = obstacle.present(next);
                    if self.world.colliders[*collider].is_enabled() != present {
                        self.world.colliders[*collider].set_enabled(present);
                    }
                    let st = obstacle.at(next);
                    if let Ok(pose) = $pose(&st.center, &st.rotation) {
                        self.world.bodies[*body].set_next_kinematic_position(pose);
                    }
                    if obstacle.motion.is_deforming() {
                        if let Ok((shape, _)) = <$shape>::from_state(&st) {
                            self.world.colliders[*collider].set_shape(SharedShape::new(shape));
                        }
                    }
                }
                self.world.integration_parameters.dt = dt;
                self.world.step();
                let body = &self.world.bodies[self.agent];
                Ok(crate::sim::ode::AgentState {
                    position: $from_glam(body.translation()),
                    velocity: $from_glam(body.linvel()),
                })
            }

            fn engine_intersection(&self) -> Option<bool> {
                let narrow = &self.world.narrow_phase;
                Some(if self.contacts {
                    narrow
                        .contact_pairs_with(self.agent_collider)
                        .any(|pair| pair.has_any_active_contact())
                } else {
                    narrow.intersection_pairs_with(self.agent_collider).any(|(_, _, hit)| hit)
                })
            }
        }
    };
}

rapier_backend!(
    /// The 2D Rapier backend (rapier2d-f64): see the module documentation.
    Rapier2d,
    rapier2d_f64,
    2,
    crate::oracle::ellipse::Ellipse,
    crate::convert::pose2,
    crate::convert::vec2_to_glam,
    crate::convert::vec2_from_glam,
    crate::convert::pose2_parts
);

rapier_backend!(
    /// The 3D Rapier backend (rapier3d-f64): see the module documentation.
    Rapier3d,
    rapier3d_f64,
    3,
    crate::oracle::ellipsoid::Ellipsoid,
    crate::convert::pose3,
    crate::convert::vec3_to_glam,
    crate::convert::vec3_from_glam,
    crate::convert::pose3_parts
);

/// The error of an obstacle that Rapier/parry cannot take.
fn shape_error(
    world: &str,
) -> impl Fn((String, crate::oracle::OracleError)) -> super::RunError + '_ {
    move |(obstacle, source)| super::RunError::Shape {
        world: world.to_string(),
        obstacle,
        source,
    }
}

/// The Rapier backend, `rapier` (the default).
pub const BACKEND: super::backend::Backend = super::backend::Backend {
    name: "rapier",
    help: "Rapier (rapier2d-f64 / rapier3d-f64)",
    two: |i| {
        let w = i.world;
        let r = Rapier2d::new(
            &w.initial_state(),
            w.agent.radius,
            w.agent.mass,
            i.obstacles,
            i.contacts,
        );
        Ok(Box::new(r.map_err(shape_error(&w.name))?))
    },
    three: |i| {
        let w = i.world;
        let r = Rapier3d::new(
            &w.initial_state(),
            w.agent.radius,
            w.agent.mass,
            i.obstacles,
            i.contacts,
        );
        Ok(Box::new(r.map_err(shape_error(&w.name))?))
    },
};
