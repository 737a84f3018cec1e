//! A cell list over the pedestrians: which pedestrians may lie within a radius of another.
//!
//! The plane is cut into square cells of side `size ≥ radius` over the box of the positions;
//! every pedestrian within `radius` of pedestrian i lies in i's cell or one of its 8
//! neighbours. [`CellList::candidates`] marks those pedestrians in a bit set, so that the
//! caller visits them in increasing index, the order of the all-pairs loop: a sum over the
//! candidates that skips the same pairs as the all-pairs loop is the same sum, bit for bit.
//!
//! The cell side carries a relative margin of 10⁻⁶ over the radius, far above the rounding of
//! the cell index `⌊(x − x_min)/size⌋` (a few ulps of the index), so two points whose
//! coordinates differ by at most `radius` never land two cells apart.

use nalgebra::Vector2;

/// The relative margin of the cell side over the radius.
const MARGIN: f64 = 1e-6;

/// Below this many cells the 3 × 3 block around a pedestrian holds most of the crowd, and
/// marking the candidates costs more than the distance tests it saves (about 11 instructions
/// per candidate against 8 per test): no cell list is built.
const MIN_CELLS: usize = 8;

/// A cell list (buffers kept between steps).
#[derive(Clone, Debug, Default)]
pub struct CellList {
    origin: Vector2<f64>,
    size: f64,
    nx: usize,
    ny: usize,
    /// `start[c]..start[c + 1]` indexes `members` for cell `c = cy·nx + cx`.
    start: Vec<usize>,
    /// Pedestrian indices grouped by cell, increasing within each cell.
    members: Vec<usize>,
    /// The cell of each pedestrian, `(cx, cy)`.
    cell: Vec<(usize, usize)>,
    /// The next free slot of each cell while sorting.
    next: Vec<usize>,
}

impl CellList {
    /// Sorts `positions` into cells for neighbours within `radius`. Returns `false` (and
    /// builds nothing) when the radius or a position is not finite, or when there would be
    /// fewer than `MIN_CELLS` cells: the caller then visits every pair.
    pub fn build(&mut self, positions: &[Vector2<f64>], radius: f64) -> bool {
        let finite = positions.iter().all(|p| p.x.is_finite() && p.y.is_finite());
        if !(radius.is_finite() && radius >= 0.0 && finite) || positions.is_empty() {
            return false;
        }
        let (mut lo, mut hi) = (positions[0], positions[0]);
        for p in positions {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let span = hi - lo;
        // At most about 4 cells per pedestrian (a sparse crowd gets larger cells, which only
        // adds candidates).
        let limit = 4 * positions.len() + 16;
        let mut size = (radius * (1.0 + MARGIN)).max(f64::MIN_POSITIVE);
        let count = |size: f64| {
            (
                (span.x / size).floor() as usize + 1,
                (span.y / size).floor() as usize + 1,
            )
        };
        let (mut nx, mut ny) = count(size);
        while nx.saturating_mul(ny) > limit {
            size *= 2.0;
            (nx, ny) = count(size);
        }
        if nx * ny < MIN_CELLS {
            return false;
        }
        self.origin = lo;
        self.size = size;
        self.nx = nx;
        self.ny = ny;
        self.cell.clear();
        self.cell.extend(positions.iter().map(|p| {
            let c = |x: f64, x0: f64, n: usize| (((x - x0) / size).floor() as usize).min(n - 1);
            (c(p.x, lo.x, nx), c(p.y, lo.y, ny))
        }));
        // A counting sort by cell, stable: indices stay increasing within a cell.
        self.start.clear();
        self.start.resize(nx * ny + 1, 0);
        for &(cx, cy) in &self.cell {
            self.start[cy * nx + cx + 1] += 1;
        }
        for c in 0..nx * ny {
            self.start[c + 1] += self.start[c];
        }
        self.members.clear();
        self.members.resize(positions.len(), 0);
        self.next.clear();
        self.next.extend_from_slice(&self.start);
        for (i, &(cx, cy)) in self.cell.iter().enumerate() {
            let c = cy * nx + cx;
            self.members[self.next[c]] = i;
            self.next[c] += 1;
        }
        true
    }

    /// Sets in `mask` (one bit per pedestrian, `mask.len() ≥ ⌈n/64⌉`, cleared by the caller)
    /// every pedestrian in the 3 × 3 cells around pedestrian `i`'s, `i` included: a superset
    /// of the pedestrians within the radius of `i`.
    pub fn candidates(&self, i: usize, mask: &mut [u64]) {
        let (cx, cy) = self.cell[i];
        for y in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
            let row = y * self.nx;
            let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(self.nx - 1));
            for &j in &self.members[self.start[row + x0]..self.start[row + x1 + 1]] {
                mask[j / 64] |= 1 << (j % 64);
            }
        }
    }
}

/// The set bits of `mask` in increasing order (bit `j` of word `j / 64`).
pub fn set_bits(mask: &[u64]) -> impl Iterator<Item = usize> + '_ {
    mask.iter().enumerate().flat_map(|(w, &word)| {
        let mut bits = word;
        std::iter::from_fn(move || {
            if bits == 0 {
                return None;
            }
            let b = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            Some(w * 64 + b)
        })
    })
}
