//! Outlines of obstacles for figures: the exact projection of an ellipse/ellipsoid onto a
//! coordinate plane.
//!
//! An obstacle at time t is `{c + Q S u : ‖u‖ ≤ 1}` with `S = diag(s)`, i.e. the ellipsoid of
//! shape matrix `M = Q S² Qᵀ`. Its projection onto the coordinate plane (i, j) is
//! `{c_ij + Π Q S u}`, the ellipse of shape matrix `B = Π M Πᵀ`, the 2×2 block of M on rows and
//! columns (i, j). With `B = L Lᵀ` (Cholesky), its boundary is `c_ij + L (cos φ, sin φ)`. In 2D
//! with (i, j) = (0, 1) this is the ellipse itself.

use crate::geometry::ObstacleState;

/// `n` points (closed: the first point is repeated at the end) of the outline of the projection
/// of `state` onto the coordinate plane `(i, j)`; empty if `n < 3` or an axis is out of range.
pub fn projected_outline<const D: usize>(
    state: &ObstacleState<D>,
    (i, j): (usize, usize),
    n: usize,
) -> Vec<(f64, f64)> {
    if n < 3 || i >= D || j >= D || i == j {
        return Vec::new();
    }
    let (b11, b12, b22) = projected_shape(state, (i, j));
    // Cholesky of the 2×2 block; B is positive definite for positive semi-axes.
    let l11 = b11.max(0.0).sqrt();
    let l21 = if l11 > 0.0 { b12 / l11 } else { 0.0 };
    let l22 = (b22 - l21 * l21).max(0.0).sqrt();
    let (ci, cj) = (state.center[i], state.center[j]);
    (0..=n)
        .map(|k| {
            let phi = std::f64::consts::TAU * (k % n) as f64 / n as f64;
            let (s, c) = phi.sin_cos();
            (ci + l11 * c, cj + l21 * c + l22 * s)
        })
        .collect()
}

/// The 2×2 block `(B11, B12, B22)` of `M = Q S² Qᵀ` on the coordinates `(i, j)`.
pub fn projected_shape<const D: usize>(
    state: &ObstacleState<D>,
    (i, j): (usize, usize),
) -> (f64, f64, f64) {
    let q = &state.rotation;
    let s2 = state.semi_axes.component_mul(&state.semi_axes);
    let m = |a: usize, b: usize| (0..D).map(|k| q[(a, k)] * s2[k] * q[(b, k)]).sum::<f64>();
    (m(i, i), m(i, j), m(j, j))
}

/// The axis-aligned bounding box `(min_i, max_i, min_j, max_j)` of the projection onto
/// `(i, j)`: `c ± sqrt(B_kk)` (the support function of the ellipse along the axes).
pub fn projected_box<const D: usize>(
    state: &ObstacleState<D>,
    (i, j): (usize, usize),
) -> (f64, f64, f64, f64) {
    let (b11, _, b22) = projected_shape(state, (i, j));
    let (ri, rj) = (b11.max(0.0).sqrt(), b22.max(0.0).sqrt());
    (
        state.center[i] - ri,
        state.center[i] + ri,
        state.center[j] - rj,
        state.center[j] + rj,
    )
}
