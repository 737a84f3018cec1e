//! A control-barrier-function safety filter over the nominal PD law, with a second-order
//! (high-order) barrier per obstacle for the double integrator (Nguyen & Sreenath 2016,
//! "Exponential control barrier functions for enforcing high relative-degree safety-critical
//! constraints", ACC; Xiao & Belta 2019, "Control barrier functions for systems with high
//! relative degree", CDC; Ames et al. 2019, "Control barrier functions: theory and
//! applications", ECC).
//!
//! Barrier of obstacle k (semi-axes inflated by the agent's radius, `a = s + r`, `ȧ = ṡ`):
//! `h = ‖z‖² − 1`, `z = y ∘ a⁻¹`, `y = Qᵀ (P − c)`; `h > 0` outside. With `ρ = P − c`,
//! `ρ̇ = V − v`, `Q̇ = Ω Q` (the obstacle's motion, rotation and growth):
//!
//! - `ẏ = Qᵀ (ρ̇ − Ω ρ)`, `ż = ẏ ∘ a⁻¹ − y ∘ ȧ ∘ a⁻²`, `ḣ = 2 z·ż`;
//! - `ÿ = Qᵀ (u − 2 Ω ρ̇ + Ω² ρ)`, `z̈ = ÿ ∘ a⁻¹ − 2 ẏ ∘ ȧ ∘ a⁻² + 2 y ∘ ȧ² ∘ a⁻³`;
//! - `ḧ = 2‖ż‖² + 2 z·z̈ = A_k·u + b_k`, `A_k = 2 Q (z ∘ a⁻¹)` (relative degree 2).
//!
//! The high-order condition with both class-K functions linear, `ψ1 = ḣ + α h`,
//! `ψ̇1 + α ψ1 ≥ 0` (Xiao & Belta 2019, eq. 9–10), is the affine constraint
//! `A_k·u ≥ −b_k − 2α ḣ − α² h` on `u`. The filter is the quadratic program
//! `min ‖u − u_nom‖²` over those constraints (and `‖u‖ ≤ ū` when the world bounds the input,
//! a second-order cone):
//!
//! - no constraint violated by `u_nom` (and `u_nom` within the bound, or its saturation
//!   satisfying every constraint): `u = u_nom`;
//! - one violated: the closed form `u = u_nom + (β − A·u_nom)/‖A‖² A` (the projection on the
//!   half-space), kept when it satisfies every other constraint and the bound;
//! - otherwise the QP, solved by `clarabel` (interior point; each row scaled to a unit
//!   normal). When the solver stops short of an answer (its iteration limit) on a program
//!   without the bound and with at most [`ENUMERATION_LIMIT`] constraints, the exact
//!   enumeration of active sets ([`project_by_enumeration`]) decides. An infeasible QP
//!   ([`CbfError::Infeasible`]) goes to the backup below, reported in the diagnostics; a
//!   solver stopped short otherwise is [`CbfError::Unsolved`].
//!
//! Walls: each face of the world's box is the half-space barrier `h = n·(P − p₀) − r`
//! ([`wall_barrier`]; `ḣ = n·V`, `ḧ = n·u`), in the same high-order form.
//!
//! Horizon (as multi-robot barrier certificates keep only the neighbours within a sensing
//! range, Wang, Ames & Egerstedt 2017, "Safety barrier certificates for collisions-free
//! multirobot systems", IEEE T-RO 33(3)): obstacle k enters the program only when its clearance
//! is at most `κ d_k` (`d_k` its influence distance, the world's `d_i`, `κ = 1`) or at most
//! [`TIME_HORIZON`] `= 1 s` times the speed at which the agent closes on its closest point
//! (so that a fast agent still sees what it reaches within a second). A horizon
//! that grows with the speed (`d_k + τ ‖V − V_b‖`, τ ≥ 0.25 s) was tried and fed back: more
//! far constraints, larger relaxed inputs, higher speed. The ellipse's barrier `‖z‖² − 1` grows with the square of the
//! distance, and so do its rates: a far pedestrian that turns (its `Ω` enters `ḧ` through
//! `Ω² ρ`) gave constraints of 10⁴–10⁵ m/s² that made the program infeasible at t = 0 in most
//! crowd worlds. The obstacles left out are counted in the diagnostic `beyond`.
//!
//! When the exact program is still infeasible (a pedestrian that ignores the agent walks into
//! it, or corners it against a wall), the default is a braking backup (as backup-set CBFs fall
//! back on a known safe manoeuvre, Gurriet et al. 2020, "Scalable safety-critical control of
//! robotic systems", IEEE Access 8): `u = −kv V` (saturated to `ū`), the nominal law's damping
//! alone. With `slack_penalty: p` the filter instead solves the relaxed program
//! `min ‖u − u_nom‖² + p Σ_k δ_k²` subject to `Â_k·u + δ_k ≥ β̂_k`, `δ_k ≥ 0` (rows scaled to
//! unit normals) and the bound (a slack per barrier with a large penalty, e.g. `p = 10⁴`; Ames
//! et al. 2019, §IV). Without an input bound its solution follows the far constraints' large
//! demands and diverged in crowds, hence not the default. Either way the step is reported in
//! the diagnostic `relaxed` (1), with the largest slack in `slack` (m/s², 0 for the backup).
//!
//! Why the exact program was infeasible in crowds with every obstacle as its ellipse
//! (`disc_beyond: null`, `α = 2`; measured on the crowd family's tuning seeds
//! 100000–100199, `examples/baseline_steps`; docs/controllers.md): without an input bound a
//! single affine constraint is always feasible, so every infeasible step is a conflict of
//! several. By Helly's theorem in the plane, a minimal infeasible subset has at most 3
//! constraints; in every infeasible step examined it had exactly 3, whose normals positively
//! span the plane: the agent chased by a pedestrian against one or two walls (75 %), or
//! between pedestrians (25 %), mostly outside the second-order safe set already (`ψ1 < 0`:
//! the pedestrian, who ignores the agent, closes faster than `α h`). In a third of them one
//! constraint demands more than 100 m/s²: a pedestrian whose heading flips at a turn (its
//! angular velocity, the difference of headings over one track step, reaches hundreds of
//! rad/s) makes the level sets of `‖z‖² − 1`, which rotate with it, sweep at hundreds of m/s
//! metres away. Larger `α` (the constraints bind later) lowers the infeasible fraction but
//! not below 1 %: 15.4 % of steps at `α = 2`, 3.8 % at `α = 16` (horizon 0.5).
//!
//! Distance barrier (`disc_beyond: δ`, default 0): an obstacle whose clearance exceeds `δ`
//! and whose bounding disc (radius `s_max + r`) the agent is more than `δ` outside enters as
//! that disc's distance barrier `h = ‖P − c‖ − s_max − r` ([`disc_barrier`]), the
//! circular-obstacle barrier of the multi-robot certificates (Wang, Ames & Egerstedt 2017)
//! as a high-order CBF (Xiao & Belta 2019). Its level sets do not rotate with the obstacle and
//! its rates grow with the relative speed, not with the squared distance; inside the disc the
//! ellipse's barrier takes over (a larger safe set, so the switch never makes a safe state
//! unsafe). Chosen on the crowd family's tuning seeds 100000–100099 (`examples/baseline_steps`;
//! evaluations not relaxed, worlds passed): ellipses `α = 2` 86.2 %, 46/100; discs `α = 2`
//! 98.0 %, 58; `α = 3` 98.95 %, 69; `α = 4` 99.44 %, 66; `α = 8` 99.82 %, 68 (one numerical
//! failure); `δ = 0.3`, `α = 4` 97.5 %. Hence the defaults `δ = 0`, `α = 4`.
//!
//! Composition (`compose: κ`, Molnar & Ames 2023, "Composing control barrier functions for
//! complex safety specifications", IEEE L-CSS 7; Breeden & Panagou 2023, "Compositions of
//! multiple control barrier functions under input constraints", ACC): every barrier (walls
//! included) enters as one smooth minimum ([`compose`]), a single constraint that is feasible
//! whenever its gradient is not zero. It removes the infeasibility, but the large demands of
//! the flipping pedestrians then act instead of being refused: the agent left the domain by up
//! to 223 m in 40 crowd worlds, so it is not the default.
//!
//! Defaults: the nominal law's `kp = 4 s⁻²`, `kv = 4 s⁻¹` ([`super::nominal`]), and
//! `α = 4 s⁻¹` (both roots of `λ² + 2αλ + α²` at `−2ωn`, twice the nominal law's bandwidth;
//! chosen on the crowd family's tuning seeds, "Distance barrier" above).
//!
//! Inflating the semi-axes by the radius approximates the Minkowski sum of the ellipse and the
//! agent's ball (exact for a point agent; the oracle judges the run either way).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT,
};
use nalgebra::SVector;

use super::nominal::NominalParams;
use super::params::{ParameterError, require};
use super::{Domain, Environment, Face, finite};
use crate::control::saturate;
use crate::geometry::Obstacle;
use crate::sim::controller::{ControlError, ControlOutput, Controller, Diagnostics};

/// The time horizon `τ`, s: an obstacle closer than `τ` times the closing speed stays in the
/// program (module docs).
pub const TIME_HORIZON: f64 = 1.0;

/// The default horizon, in influence distances (module docs).
pub const DEFAULT_HORIZON: f64 = 1.0;

/// The default rate `α` of both class-K functions, s⁻¹ (module docs, "Distance barrier").
pub const DEFAULT_ALPHA: f64 = 4.0;

/// The smooth minimum of `constraints` with sharpness `kappa` as one second-order barrier
/// (module docs, "Composition"): `h_c = −(1/κ) ln Σ_k e^{−κ h_k} ≤ min_k h_k`, weights
/// `w_k = e^{−κ h_k}/Σ_j e^{−κ h_j}`, `ḣ_c = Σ w_k ḣ_k`,
/// `ḧ_c = Σ w_k ḧ_k − κ (Σ w_k ḣ_k² − ḣ_c²)`, so `A_c = Σ w_k A_k` and
/// `b_c = Σ w_k b_k − κ (Σ w_k ḣ_k² − ḣ_c²)` with `b_k = −β_k − 2α ḣ_k − α² h_k`.
/// `None` without constraints.
pub fn compose<const D: usize>(
    constraints: &[BarrierConstraint<D>],
    kappa: f64,
    alpha: f64,
) -> Option<BarrierConstraint<D>> {
    let h_min = constraints
        .iter()
        .map(|c| c.h)
        .fold(f64::INFINITY, f64::min);
    if !h_min.is_finite() {
        return None;
    }
    // Shifted by the smallest barrier, so that the exponentials cannot overflow.
    let e: Vec<f64> = constraints
        .iter()
        .map(|c| (-kappa * (c.h - h_min)).exp())
        .collect();
    let total: f64 = e.iter().sum();
    let mut a = SVector::<f64, D>::zeros();
    let (mut h_dot, mut h_dot2, mut b) = (0.0, 0.0, 0.0);
    for (c, e) in constraints.iter().zip(&e) {
        let w = e / total;
        let b_k = -c.beta - 2.0 * alpha * c.h_dot - alpha * alpha * c.h;
        a += c.a * w;
        h_dot += w * c.h_dot;
        h_dot2 += w * c.h_dot * c.h_dot;
        b += w * b_k;
    }
    let h = h_min - total.ln() / kappa;
    let b = b - kappa * (h_dot2 - h_dot * h_dot).max(0.0);
    Some(BarrierConstraint {
        a,
        beta: -b - 2.0 * alpha * h_dot - alpha * alpha * h,
        h,
        h_dot,
    })
}

/// Parameters of the filter (module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CbfParams {
    /// The nominal PD law's proportional gain, s⁻².
    pub kp: f64,
    /// The nominal PD law's derivative gain, s⁻¹.
    pub kv: f64,
    /// The rate `α > 0` of both linear class-K functions, s⁻¹.
    pub alpha: f64,
    /// The horizon `κ > 0`: an obstacle whose clearance to the agent's ball exceeds `κ d_k`
    /// (`d_k` its influence distance) enters no constraint; `None`: every obstacle does
    /// (module docs).
    pub horizon: Option<f64>,
    /// The penalty `p > 0` of the slacks of the relaxed program, solved only when the exact
    /// one is infeasible; `None`: the braking backup then (module docs).
    pub slack_penalty: Option<f64>,
    /// The sharpness `κ > 0` of the smooth minimum that composes every barrier into one
    /// (module docs, "Composition"); `None`: one constraint per barrier.
    pub compose: Option<f64>,
    /// The distance `δ ≥ 0`, m, beyond which an obstacle enters as the distance barrier of
    /// its bounding disc ([`disc_barrier`]) instead of its ellipse's (module docs, "Distance
    /// barrier"); default 0 (the disc wherever the agent is outside it); `None`: every
    /// obstacle as its ellipse.
    pub disc_beyond: Option<f64>,
}

impl Default for CbfParams {
    fn default() -> Self {
        let n = NominalParams::default();
        Self {
            kp: n.kp,
            kv: n.kv,
            alpha: DEFAULT_ALPHA,
            horizon: Some(DEFAULT_HORIZON),
            slack_penalty: None,
            compose: None,
            disc_beyond: Some(0.0),
        }
    }
}

impl CbfParams {
    /// Checks `kp > 0`, `kv ≥ 0`, `α > 0`.
    pub fn validate(&self) -> Result<(), ParameterError> {
        self.nominal().validate()?;
        require("alpha", self.alpha, self.alpha > 0.0, "a number > 0")?;
        if let Some(h) = self.horizon {
            require("horizon", h, h > 0.0, "a number > 0 or null")?;
        }
        if let Some(p) = self.slack_penalty {
            require("slack_penalty", p, p > 0.0, "a number > 0 or null")?;
        }
        if let Some(k) = self.compose {
            require("compose", k, k > 0.0, "a number > 0 or null")?;
        }
        if let Some(d) = self.disc_beyond {
            require("disc_beyond", d, d >= 0.0, "a number >= 0 or null")?;
        }
        Ok(())
    }

    fn nominal(&self) -> NominalParams {
        NominalParams {
            kp: self.kp,
            kv: self.kv,
        }
    }
}

/// Why the filter has no input to give.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CbfError {
    /// The constraints (with the input bound, if any) admit no input.
    #[error(
        "the CBF quadratic program is infeasible at t = {t} ({constraints} barrier constraints{bound}): solver status {status}"
    )]
    Infeasible {
        /// Time of the evaluation.
        t: f64,
        /// Number of barrier constraints.
        constraints: usize,
        /// `", with the input bound"` when the bound was part of the program.
        bound: &'static str,
        /// The solver's status.
        status: String,
    },
    /// The solver stopped without a solution or a certificate of infeasibility (e.g. at its
    /// iteration limit).
    #[error(
        "the CBF quadratic program was not solved at t = {t} ({constraints} barrier constraints{bound}): solver status {status}"
    )]
    Unsolved {
        /// Time of the evaluation.
        t: f64,
        /// Number of barrier constraints.
        constraints: usize,
        /// `", with the input bound"` when the bound was part of the program.
        bound: &'static str,
        /// The solver's status.
        status: String,
    },
    /// A barrier, its derivatives or the solution is not finite.
    #[error("the CBF {what} is not finite at t = {t}")]
    NonFinite {
        /// What was computed.
        what: &'static str,
        /// Time of the evaluation.
        t: f64,
    },
}

/// One barrier constraint `A·u ≥ β` and the barrier's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarrierConstraint<const D: usize> {
    /// `A = ∂ḧ/∂u`.
    pub a: SVector<f64, D>,
    /// The bound `β = −b − 2α ḣ − α² h`.
    pub beta: f64,
    /// The barrier `h`.
    pub h: f64,
    /// Its rate `ḣ`.
    pub h_dot: f64,
}

/// The second-order barrier of `obstacle` for an agent of radius `radius` at `(t, P, V)`
/// with rate `α` (module docs).
pub fn barrier<const D: usize>(
    obstacle: &Obstacle<D>,
    radius: f64,
    alpha: f64,
    t: f64,
    position: &SVector<f64, D>,
    velocity: &SVector<f64, D>,
) -> BarrierConstraint<D> {
    let st = obstacle.at(t);
    let a = st.semi_axes.add_scalar(radius);
    let a_dot = st.semi_axes_rate;
    let omega = st.angular_velocity;
    let rho = position - st.center;
    let rho_dot = velocity - st.velocity;
    let y = st.rotation.tr_mul(&rho);
    let y_dot = st.rotation.tr_mul(&(rho_dot - omega * rho));
    let z = y.component_div(&a);
    let a2 = a.component_mul(&a);
    let a3 = a2.component_mul(&a);
    let z_dot = y_dot.component_div(&a) - y.component_mul(&a_dot).component_div(&a2);
    let h = z.norm_squared() - 1.0;
    let h_dot = 2.0 * z.dot(&z_dot);
    // ÿ without u: Qᵀ (−2 Ω ρ̇ + Ω² ρ).
    let y_ddot_free = st
        .rotation
        .tr_mul(&(omega * (omega * rho) - omega * rho_dot * 2.0));
    let z_ddot_free = y_ddot_free.component_div(&a)
        - y_dot.component_mul(&a_dot).component_div(&a2) * 2.0
        + y.component_mul(&a_dot)
            .component_mul(&a_dot)
            .component_div(&a3)
            * 2.0;
    let b = 2.0 * z_dot.norm_squared() + 2.0 * z.dot(&z_ddot_free);
    let gain = st.rotation * z.component_div(&a) * 2.0;
    BarrierConstraint {
        a: gain,
        beta: -b - 2.0 * alpha * h_dot - alpha * alpha * h,
        h,
        h_dot,
    }
}

/// The second-order distance barrier of the disc (ball) that bounds `obstacle`, for an agent
/// of radius `radius` at `(t, P, V)` with rate `α` (module docs, "Distance barrier"):
/// `h = ‖ρ‖ − R`, `R = s_max + r`, `ρ = P − c`, `n = ρ/‖ρ‖`; `ḣ = n·ρ̇ − Ṙ`;
/// `ḧ = n·u + (‖ρ̇‖² − (n·ρ̇)²)/‖ρ‖` with the obstacle's acceleration and `R̈` taken as zero
/// (as for the ellipse), so `A = n`, `b = (‖ρ̇‖² − (n·ρ̇)²)/‖ρ‖`. It does not depend on the
/// obstacle's rotation. `None` at the disc's center (no normal).
pub fn disc_barrier<const D: usize>(
    obstacle: &Obstacle<D>,
    radius: f64,
    alpha: f64,
    t: f64,
    position: &SVector<f64, D>,
    velocity: &SVector<f64, D>,
) -> Option<BarrierConstraint<D>> {
    let st = obstacle.at(t);
    let (i, s_max) = st.semi_axes.argmax();
    let rho = position - st.center;
    let d = rho.norm();
    if !(d > 0.0) {
        return None;
    }
    let n = rho / d;
    let rho_dot = velocity - st.velocity;
    let n_dot_rho = n.dot(&rho_dot);
    let h = d - (s_max + radius);
    let h_dot = n_dot_rho - st.semi_axes_rate[i];
    let b = (rho_dot.norm_squared() - n_dot_rho * n_dot_rho) / d;
    Some(BarrierConstraint {
        a: n,
        beta: -b - 2.0 * alpha * h_dot - alpha * alpha * h,
        h,
        h_dot,
    })
}

/// The second-order barrier of a wall face for an agent of radius `radius` at `(P, V)` with
/// rate `α`: the half-space barrier `h = n·(P − p₀) − r` (Ames et al. 2019, §III; the same
/// high-order form as the obstacles, Xiao & Belta 2019, eq. 9–10), with `ḣ = n·V` and
/// `ḧ = n·u` (relative degree 2), so `A = n` and `β = −2α ḣ − α² h`.
pub fn wall_barrier<const D: usize>(
    face: &Face<D>,
    radius: f64,
    alpha: f64,
    position: &SVector<f64, D>,
    velocity: &SVector<f64, D>,
) -> BarrierConstraint<D> {
    let h = face.distance(position) - radius;
    let h_dot = face.normal.dot(velocity);
    BarrierConstraint {
        a: face.normal,
        beta: -2.0 * alpha * h_dot - alpha * alpha * h,
        h,
        h_dot,
    }
}

/// Slack on the constraints when checking a candidate input (relative to the constraint's
/// scale), so that a projection exactly on a constraint counts as satisfying it.
const SLACK: f64 = 1e-9;

fn satisfies<const D: usize>(c: &BarrierConstraint<D>, u: &SVector<f64, D>) -> bool {
    c.a.dot(u) >= c.beta - SLACK * (1.0 + c.beta.abs() + c.a.norm() * u.norm())
}

/// The largest number of constraints for which [`project_by_enumeration`] backs up the
/// interior-point solver.
pub const ENUMERATION_LIMIT: usize = 8;

/// The exact projection of `u_nom` on `{u : A_k·u ≥ β_k ∀k}` by enumerating the active sets of
/// at most `D` constraints with linearly independent normals (an optimum always has one, by
/// Carathéodory's theorem on the KKT multipliers): for each set S, `u = u_nom + Σ_S λ_j A_j`
/// with `A_j·u = β_j` on S; kept when `λ ≥ 0` and every constraint holds. `None`: no set
/// qualifies, so the constraints admit no input.
pub fn project_by_enumeration<const D: usize>(
    constraints: &[BarrierConstraint<D>],
    u_nom: &SVector<f64, D>,
) -> Option<SVector<f64, D>> {
    if constraints.iter().all(|c| satisfies(c, u_nom)) {
        return Some(*u_nom);
    }
    let m = constraints.len();
    let mut best: Option<(f64, SVector<f64, D>)> = None;
    let mut set = Vec::with_capacity(D);
    // Every subset of size 1..=D, by a bit mask (m ≤ ENUMERATION_LIMIT).
    for mask in 1u32..(1u32 << m) {
        if mask.count_ones() as usize > D {
            continue;
        }
        set.clear();
        set.extend((0..m).filter(|i| mask & (1 << i) != 0));
        let k = set.len();
        // G λ = β_S − A_S u_nom, G = A_S A_Sᵀ (k ≤ 3), by Gaussian elimination.
        let mut g = [[0.0f64; 4]; 3];
        for (r, &i) in set.iter().enumerate() {
            for (c, &j) in set.iter().enumerate() {
                g[r][c] = constraints[i].a.dot(&constraints[j].a);
            }
            g[r][3] = constraints[i].beta - constraints[i].a.dot(u_nom);
        }
        let scale = (0..k).map(|r| g[r][r]).fold(0.0f64, f64::max);
        let mut singular = false;
        for col in 0..k {
            let pivot = (col..k).max_by(|&x, &y| g[x][col].abs().total_cmp(&g[y][col].abs()));
            let Some(pivot) = pivot else { break };
            if g[pivot][col].abs() <= 1e-12 * scale {
                singular = true;
                break;
            }
            g.swap(col, pivot);
            for r in 0..k {
                if r != col {
                    let f = g[r][col] / g[col][col];
                    for c in col..4 {
                        g[r][c] -= f * g[col][c];
                    }
                }
            }
        }
        if singular {
            continue;
        }
        let lambda: Vec<f64> = (0..k).map(|r| g[r][3] / g[r][r]).collect();
        if lambda.iter().any(|l| *l < 0.0) {
            continue;
        }
        let mut u = *u_nom;
        for (l, &i) in lambda.iter().zip(&set) {
            u += constraints[i].a * *l;
        }
        if !constraints.iter().all(|c| satisfies(c, &u)) {
            continue;
        }
        let cost = (u - u_nom).norm_squared();
        if best.is_none_or(|(b, _)| cost < b) {
            best = Some((cost, u));
        }
    }
    best.map(|(_, u)| u)
}

/// What one evaluation of the filter gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filtered<const D: usize> {
    /// The input.
    pub u: SVector<f64, D>,
    /// Whether the input bound is active.
    pub saturated: bool,
    /// The constraints violated by the nominal input.
    pub active: usize,
    /// Whether the QP was solved (more than one constraint active, or the bound).
    pub qp: bool,
    /// The smallest barrier `h` among the constraints (∞ without any).
    pub h_min: f64,
    /// The barrier constraints in the program (walls included).
    pub constraints: usize,
    /// The obstacles left out, beyond the horizon.
    pub beyond: usize,
    /// The obstacles in the program as their bounding disc's distance barrier.
    pub discs: usize,
    /// When the program was infeasible and was relaxed: the largest slack `δ_k`, m/s².
    pub slack: Option<f64>,
    /// Whether the program was infeasible and the braking backup gave the input.
    pub backup: bool,
}

/// The CBF safety filter (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Cbf<const D: usize> {
    params: CbfParams,
    goal: SVector<f64, D>,
    obstacles: Vec<Obstacle<D>>,
    influence: Vec<f64>,
    faces: Vec<Face<D>>,
    radius: f64,
    max_input: Option<f64>,
    constraints: Vec<BarrierConstraint<D>>,
}

impl<const D: usize> Cbf<D> {
    /// The filter for `env`.
    pub fn new(params: CbfParams, env: Environment<D>) -> Result<Self, ParameterError> {
        params.validate()?;
        Ok(Self {
            params,
            goal: env.goal,
            constraints: Vec::with_capacity(env.obstacles.len()),
            influence: (0..env.obstacles.len())
                .map(|k| env.influence.get(k).copied().unwrap_or(0.0))
                .collect(),
            obstacles: env.obstacles,
            faces: env
                .domain
                .map_or_else(Vec::new, |(d, _): (Domain<D>, f64)| d.faces().collect()),
            radius: env.agent_radius,
            max_input: env.max_input,
        })
    }

    fn within_bound(&self, u: &SVector<f64, D>) -> bool {
        self.max_input.is_none_or(|b| u.norm() <= b * (1.0 + SLACK))
    }

    /// The relaxed program `min ‖u − u_nom‖² + p Σ_k δ_k²` subject to `Â_k·u + δ_k ≥ β̂_k`,
    /// `δ_k ≥ 0` (each row scaled to a unit normal `Â_k`, so `δ_k` is in m/s² along it) and
    /// the bound, by clarabel: always feasible. Returns the input and the largest `δ_k`.
    fn solve_relaxed(
        &self,
        t: f64,
        u_nom: &SVector<f64, D>,
        penalty: f64,
    ) -> Result<(SVector<f64, D>, f64), CbfError> {
        let m = self.constraints.len();
        let n = D + m;
        let diagonal: Vec<f64> = (0..n).map(|i| if i < D { 1.0 } else { penalty }).collect();
        let p = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), diagonal.clone());
        // The program in units of σ (u = σ ũ, δ = σ δ̃): the same minimiser, with data of
        // order 1 whatever the scale of the barriers.
        let scaled_beta = |c: &BarrierConstraint<D>| {
            let scale = c.a.norm();
            c.beta / if scale > 0.0 { scale } else { 1.0 }
        };
        let sigma = self
            .constraints
            .iter()
            .map(|c| scaled_beta(c).abs())
            .fold(u_nom.norm(), f64::max)
            .max(1.0);
        let q: Vec<f64> = (0..n)
            .map(|i| if i < D { -u_nom[i] / sigma } else { 0.0 })
            .collect();
        let rows = 2 * m + if self.max_input.is_some() { D + 1 } else { 0 };
        let mut dense = vec![vec![0.0; n]; rows];
        let mut b = vec![0.0; rows];
        for (i, c) in self.constraints.iter().enumerate() {
            let scale = c.a.norm();
            let scale = if scale > 0.0 { scale } else { 1.0 };
            for j in 0..D {
                dense[i][j] = -c.a[j] / scale;
            }
            dense[i][D + i] = -1.0;
            b[i] = -c.beta / scale / sigma;
            dense[m + i][D + i] = -1.0;
        }
        let mut cones: Vec<SupportedConeT<f64>> = vec![NonnegativeConeT(2 * m)];
        if let Some(bound) = self.max_input {
            b[2 * m] = bound / sigma;
            for j in 0..D {
                dense[2 * m + 1 + j][j] = -1.0;
            }
            cones.push(SecondOrderConeT(D + 1));
        }
        let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
        for j in 0..n {
            for (i, row) in dense.iter().enumerate() {
                if row[j] != 0.0 {
                    rowval.push(i);
                    nzval.push(row[j]);
                }
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(rows, n, colptr, rowval, nzval);
        let settings = DefaultSettings {
            verbose: false,
            ..DefaultSettings::default()
        };
        let unsolved = |status: String| CbfError::Unsolved {
            t,
            constraints: m,
            bound: if self.max_input.is_some() {
                ", with the input bound, relaxed"
            } else {
                ", relaxed"
            },
            status,
        };
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
            .map_err(|e| unsolved(format!("{e:?}")))?;
        solver.solve();
        let status = solver.solution.status;
        if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            return Err(unsolved(format!("{status:?}")));
        }
        let x = &solver.solution.x;
        let u = SVector::<f64, D>::from_iterator(x[..D].iter().map(|x| x * sigma));
        let slack = sigma * x[D..].iter().copied().fold(0.0f64, f64::max);
        if !(finite(&u) && slack.is_finite()) {
            return Err(CbfError::NonFinite {
                what: "relaxed solution",
                t,
            });
        }
        Ok((u, slack))
    }

    /// `min ‖u − u_nom‖²` subject to every constraint and the bound, by clarabel.
    fn solve_qp(&self, t: f64, u_nom: &SVector<f64, D>) -> Result<SVector<f64, D>, CbfError> {
        let m = self.constraints.len();
        let p = CscMatrix::identity(D);
        let q: Vec<f64> = u_nom.iter().map(|x| -x).collect();
        let rows = m + if self.max_input.is_some() { D + 1 } else { 0 };
        // Column-major dense A (rows × D), then CSC.
        let mut dense = vec![vec![0.0; D]; rows];
        let mut b = vec![0.0; rows];
        // Each row scaled to a unit normal (the same half-space, better conditioned).
        for (i, c) in self.constraints.iter().enumerate() {
            let scale = c.a.norm();
            let scale = if scale > 0.0 { scale } else { 1.0 };
            for j in 0..D {
                dense[i][j] = -c.a[j] / scale;
            }
            b[i] = -c.beta / scale;
        }
        let mut cones: Vec<SupportedConeT<f64>> = vec![NonnegativeConeT(m)];
        if let Some(bound) = self.max_input {
            b[m] = bound;
            for j in 0..D {
                dense[m + 1 + j][j] = -1.0;
            }
            cones.push(SecondOrderConeT(D + 1));
        }
        let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
        for j in 0..D {
            for (i, row) in dense.iter().enumerate() {
                if row[j] != 0.0 {
                    rowval.push(i);
                    nzval.push(row[j]);
                }
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(rows, D, colptr, rowval, nzval);
        let settings = DefaultSettings {
            verbose: false,
            ..DefaultSettings::default()
        };
        let bound = if self.max_input.is_some() {
            ", with the input bound"
        } else {
            ""
        };
        let unsolved = |status: String| CbfError::Unsolved {
            t,
            constraints: m,
            bound,
            status,
        };
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
            .map_err(|e| unsolved(format!("{e:?}")))?;
        solver.solve();
        let status = solver.solution.status;
        match status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(CbfError::Infeasible {
                    t,
                    constraints: m,
                    bound,
                    status: format!("{status:?}"),
                });
            }
            _ => {
                // The solver stopped short: without the bound and with few constraints, the
                // exact active-set enumeration decides.
                if self.max_input.is_none() && m <= ENUMERATION_LIMIT {
                    return match project_by_enumeration(&self.constraints, u_nom) {
                        Some(u) => Ok(u),
                        None => Err(CbfError::Infeasible {
                            t,
                            constraints: m,
                            bound,
                            status: format!(
                                "{status:?}; no active set satisfies the KKT conditions"
                            ),
                        }),
                    };
                }
                return Err(unsolved(format!("{status:?}")));
            }
        }
        let u = SVector::<f64, D>::from_iterator(solver.solution.x.iter().copied());
        if !finite(&u) {
            return Err(CbfError::NonFinite {
                what: "solution",
                t,
            });
        }
        Ok(u)
    }

    /// The barrier of obstacle `o`: its bounding disc's when the agent is more than
    /// `disc_beyond` outside both the ellipse and the disc (the disc's clearance is at most the
    /// ellipse's), else the ellipse's; and whether it is the disc's (module docs).
    fn obstacle_barrier(
        &self,
        o: &Obstacle<D>,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> (BarrierConstraint<D>, bool) {
        let (r, alpha) = (self.radius, self.params.alpha);
        let disc = self.params.disc_beyond.and_then(|delta| {
            let clearance = o.at(t).project(position).signed_distance - r;
            let c = disc_barrier(o, r, alpha, t, position, velocity)?;
            (clearance > delta && c.h > delta).then_some(c)
        });
        match disc {
            Some(c) => (c, true),
            None => (barrier(o, r, alpha, t, position, velocity), false),
        }
    }

    /// The filtered input at `(t, P, V)` with what the filter did ([`Filtered`]).
    pub fn filter(
        &mut self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<Filtered<D>, CbfError> {
        let u_nom = self.params.nominal().input(&self.goal, position, velocity);
        self.constraints.clear();
        let mut h_min = f64::INFINITY;
        let mut beyond = 0;
        let mut discs = 0;
        for (o, d_k) in self.obstacles.iter().zip(&self.influence) {
            if !o.present(t) {
                continue;
            }
            if let Some(horizon) = self.params.horizon {
                let st = o.at(t);
                let proj = st.project(position);
                let clearance = proj.signed_distance - self.radius;
                // The speed at which the agent closes on the obstacle's closest point.
                let closing = (st.boundary_velocity(&proj.point) - velocity).dot(&proj.normal);
                if clearance > horizon * d_k && clearance > TIME_HORIZON * closing {
                    beyond += 1;
                    continue;
                }
            }
            let (c, disc) = self.obstacle_barrier(o, t, position, velocity);
            discs += usize::from(disc);
            if !(c.beta.is_finite() && finite(&c.a) && c.h.is_finite()) {
                return Err(CbfError::NonFinite { what: "barrier", t });
            }
            h_min = h_min.min(c.h);
            self.constraints.push(c);
        }
        for f in &self.faces {
            let c = wall_barrier(f, self.radius, self.params.alpha, position, velocity);
            if !(c.beta.is_finite() && c.h.is_finite()) {
                return Err(CbfError::NonFinite { what: "barrier", t });
            }
            h_min = h_min.min(c.h);
            self.constraints.push(c);
        }
        if !finite(&u_nom) {
            return Err(CbfError::NonFinite {
                what: "nominal input",
                t,
            });
        }
        if let Some(kappa) = self.params.compose
            && let Some(c) = compose(&self.constraints, kappa, self.params.alpha)
        {
            if !(c.beta.is_finite() && finite(&c.a) && c.h.is_finite()) {
                return Err(CbfError::NonFinite { what: "barrier", t });
            }
            self.constraints.clear();
            self.constraints.push(c);
        }
        let violated: Vec<usize> = (0..self.constraints.len())
            .filter(|&i| !satisfies(&self.constraints[i], &u_nom))
            .collect();
        let all = |u: &SVector<f64, D>| self.constraints.iter().all(|c| satisfies(c, u));
        let constraints = self.constraints.len();
        let done = |u, saturated, active, qp| Filtered {
            u,
            saturated,
            active,
            qp,
            h_min,
            constraints,
            beyond,
            discs,
            slack: None,
            backup: false,
        };
        let candidate = match violated.as_slice() {
            [] => Some(u_nom),
            [k] => {
                let c = &self.constraints[*k];
                let u = u_nom + c.a * ((c.beta - c.a.dot(&u_nom)) / c.a.norm_squared());
                all(&u).then_some(u)
            }
            _ => None,
        };
        if let Some(u) = candidate {
            if self.within_bound(&u) {
                return Ok(done(u, false, violated.len(), false));
            }
            let (s, _) = saturate(u, self.max_input);
            if violated.is_empty() && all(&s) {
                return Ok(done(s, true, 0, false));
            }
        }

        let (u, slack) = match (self.solve_qp(t, &u_nom), self.params.slack_penalty) {
            (Ok(u), _) => (u, None),
            (Err(CbfError::Infeasible { .. }), Some(penalty)) => {
                let (u, slack) = self.solve_relaxed(t, &u_nom, penalty)?;
                (u, Some(slack))
            }
            (Err(CbfError::Infeasible { .. }), None) => {
                // The braking backup: the nominal law's damping alone.
                let (u, saturated) = saturate(-velocity * self.params.kv, self.max_input);
                return Ok(Filtered {
                    backup: true,
                    ..done(u, saturated, violated.len(), true)
                });
            }
            (Err(e), _) => return Err(e),
        };
        let on_bound = self.max_input.is_some_and(|b| u.norm() >= b * (1.0 - 1e-6));
        Ok(Filtered {
            slack,
            ..done(u, on_bound, violated.len(), true)
        })
    }
}

impl<const D: usize> Controller<D> for Cbf<D> {
    fn control(
        &mut self,
        t: f64,
        position: &SVector<f64, D>,
        velocity: &SVector<f64, D>,
    ) -> Result<ControlOutput<D>, ControlError> {
        let f = self.filter(t, position, velocity)?;
        let mut diagnostics = Diagnostics::new();
        diagnostics.push("active", f.active as f64);
        diagnostics.push("qp", if f.qp { 1.0 } else { 0.0 });
        if f.h_min.is_finite() {
            diagnostics.push("h_min", f.h_min);
        }
        diagnostics.push("constraints", f.constraints as f64);
        diagnostics.push("beyond", f.beyond as f64);
        diagnostics.push("discs", f.discs as f64);
        diagnostics.push(
            "relaxed",
            if f.slack.is_some() || f.backup {
                1.0
            } else {
                0.0
            },
        );
        diagnostics.push("slack", f.slack.unwrap_or(0.0));
        diagnostics.push("backup", if f.backup { 1.0 } else { 0.0 });
        Ok(ControlOutput {
            u: f.u,
            saturated: f.saturated,
            diagnostics,
        })
    }
}

impl super::ControllerConfig for CbfParams {
    fn validate(&self) -> Result<(), ParameterError> {
        CbfParams::validate(self)
    }

    fn build<const D: usize>(
        &self,
        env: Environment<D>,
    ) -> Option<Result<super::BoxedController<D>, ParameterError>> {
        Some(Cbf::new(*self, env).map(|c| Box::new(c) as super::BoxedController<D>))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn constraint(a: [f64; 2], beta: f64, h: f64, h_dot: f64) -> BarrierConstraint<2> {
        BarrierConstraint {
            a: Vector2::new(a[0], a[1]),
            beta,
            h,
            h_dot,
        }
    }

    /// One barrier composes to itself; several to a lower bound of their minimum, within
    /// `ln(N)/κ` of it, with the gradient a convex combination of theirs.
    #[test]
    fn composition_is_a_smooth_lower_bound_of_the_minimum() {
        let c = constraint([1.0, 2.0], 0.7, 0.4, -0.3);
        let one = compose(&[c], 20.0, 2.0).unwrap();
        assert!((one.h - c.h).abs() < 1e-12 && (one.h_dot - c.h_dot).abs() < 1e-12);
        assert!((one.beta - c.beta).abs() < 1e-12 && (one.a - c.a).norm() < 1e-12);
        let cs = [
            c,
            constraint([-1.0, 0.0], -0.2, 0.5, 0.1),
            constraint([0.0, 1.0], 3.0, 9.0, -2.0),
        ];
        let kappa = 20.0;
        let m = compose(&cs, kappa, 2.0).unwrap();
        assert!(m.h <= 0.4 && m.h >= 0.4 - 3f64.ln() / kappa);
        // The far barrier (h = 9) has a negligible weight.
        assert!(m.a.y > 0.0 && m.a.x < 1.0 && m.a.x > -1.0);
        assert!(compose::<2>(&[], kappa, 2.0).is_none());
    }
}
