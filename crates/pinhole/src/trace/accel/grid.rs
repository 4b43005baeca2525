//! The uniform grid of the notes ("Acceleration Techniques", 1) Grids: "For a
//! given ray we check which cells it passes through & we only consider D'les
//! which belong to these cells"), traversed by the 3D-DDA of Amanatides &
//! Woo (1987).
//!
//! Built from a [`Primitives`] set's bounds; consumed by the ray tracer
//! through [`Accel`](super::Accel). The crate-internal `Level` type (one grid over a box) is also the
//! building block of the hierarchical grid in `hgrid`.
//!
//! # Layout
//! Cells are stored in compressed-sparse-row form: `offsets[c]..offsets[c+1]`
//! indexes the flat `indices` array of primitive numbers, cell
//! `c = x + nx·(y + ny·z)`. A primitive is listed in every cell its (slightly
//! widened, see `common`) box overlaps — a box test, not an exact
//! triangle–box test, because [`Primitives`] only offers bounds.
//!
//! # Resolution
//! `λ·N^(1/3)` cells along the longest axis (λ = 2 by default, so a cubic
//! scene gets about 8 cells per primitive), the other axes scaled to the box's
//! aspect so cells are near-cubic; at most 1024 cells per axis and
//! [`GridOptions::max_cells`] in all. If the primitives' boxes would then
//! make more than [`GridOptions::max_references_per_primitive`] references
//! per primitive on average (large primitives spanning many cells), the grid
//! is coarsened until they do not, so memory stays bounded whatever the
//! input.
//!
//! # Traversal
//! Amanatides & Woo step from cell to cell along the axis whose next
//! boundary (`tMax`) is nearest. Departure: `tMax` is recomputed from the
//! boundary plane's coordinate at each step instead of accumulating `tDelta`,
//! so the rounding of a cell's `t` range does not grow with the number of
//! steps (one rounding instead of hundreds). A hit found in a cell that lies
//! beyond the cell is kept as the best so far (it is a real hit), and the
//! walk goes on until the next cell starts beyond the best hit: the notes'
//! rule "counts only if its t lies within the cell" is the same answer, but
//! keeping the hit shortens every later test's interval.
//! The teapot-in-a-stadium scene defeats this structure (the teapot falls in
//! one cell); `hgrid` is the notes' remedy.

use std::time::Instant;

use glam::Vec3;

use super::common::{check_positive, prepare, vec_bytes, AccelStats, Counter, Query, SlabRay};
use crate::geometry::Aabb;
use crate::trace::accel::Primitives;
use crate::trace::{Hit, Ray};
use crate::{Error, Result};

/// Most cells along one axis of any grid level.
pub(crate) const MAX_AXIS_CELLS: u32 = 1024;

/// Tuning of the uniform grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridOptions {
    /// Cells along the longest axis per cube root of the primitive count (λ).
    pub lambda: f32,
    /// Upper limit on the number of cells (4 bytes each for the offsets).
    pub max_cells: u32,
    /// Upper limit on references per primitive, on average; the grid is
    /// coarsened until it holds.
    pub max_references_per_primitive: f32,
}

impl Default for GridOptions {
    /// λ = 2, at most 2^22 cells (16 MiB of offsets), 64 references per
    /// primitive.
    fn default() -> Self {
        GridOptions {
            lambda: 2.0,
            max_cells: 1 << 22,
            max_references_per_primitive: 64.0,
        }
    }
}

impl GridOptions {
    fn validate(&self) -> Result<()> {
        check_positive("grid lambda", self.lambda)?;
        check_positive(
            "grid max_references_per_primitive",
            self.max_references_per_primitive,
        )?;
        if self.max_cells == 0 {
            return Err(Error::invalid("grid max_cells must be at least 1"));
        }
        Ok(())
    }
}

/// The resolution for `n` primitives in a box of the given extent: about
/// `lambda · n^(1/3)` cells along the longest axis, near-cubic cells, at most
/// `max_cells` cells and [`MAX_AXIS_CELLS`] per axis.
pub(crate) fn resolution(n: usize, extent: Vec3, lambda: f32, max_cells: u32) -> [u32; 3] {
    let longest = extent.max_element();
    if n == 0 || longest <= 0.0 || !longest.is_finite() {
        return [1, 1, 1];
    }
    let per_unit = lambda * (n as f32).cbrt() / longest;
    let mut res = [0u32; 3];
    for a in 0..3 {
        res[a] = ((extent[a] * per_unit).round() as u32).clamp(1, MAX_AXIS_CELLS);
    }
    shrink_to(res, max_cells as u64)
}

/// Scales a resolution down until it has at most `max_cells` cells.
fn shrink_to(mut res: [u32; 3], max_cells: u64) -> [u32; 3] {
    let cells = |r: [u32; 3]| r.iter().map(|&x| x as u64).product::<u64>();
    while cells(res) > max_cells {
        let f = (max_cells as f64 / cells(res) as f64).cbrt();
        let shrunk = res.map(|x| ((x as f64 * f).floor() as u32).max(1));
        // Floor may not move a axis of 1..3 cells; force progress.
        res = if shrunk == res {
            let a = (0..3).max_by_key(|&a| res[a]).unwrap_or(0);
            let mut r = res;
            r[a] = (r[a] - 1).max(1);
            r
        } else {
            shrunk
        };
    }
    res
}

/// One uniform grid over a box: the uniform grid itself, or one level of the
/// hierarchical grid.
#[derive(Clone, Debug)]
pub(crate) struct Level {
    /// The box the cells tile.
    pub bounds: Aabb,
    /// Cells per axis.
    pub res: [u32; 3],
    /// Size of one cell.
    pub cell_size: Vec3,
    /// Cells per unit length.
    pub inv_cell_size: Vec3,
    /// CSR offsets, one per cell plus one.
    pub offsets: Vec<u32>,
    /// Primitive numbers, cell after cell.
    pub indices: Vec<u32>,
}

impl Level {
    /// The geometry of a grid over `bounds` (every extent positive) with no
    /// cells filled.
    pub fn empty(bounds: Aabb, res: [u32; 3]) -> Level {
        let r = Vec3::new(res[0] as f32, res[1] as f32, res[2] as f32);
        let extent = bounds.max - bounds.min;
        Level {
            bounds,
            res,
            cell_size: extent / r,
            inv_cell_size: r / extent,
            offsets: Vec::new(),
            indices: Vec::new(),
        }
    }

    /// A filled grid over `bounds` (every extent positive) for `items`: the
    /// resolution of [`resolution`], coarsened until the references number
    /// at most `refs_per_prim` per item on average.
    pub fn build(
        items: &[(u32, Aabb)],
        bounds: Aabb,
        lambda: f32,
        max_cells: u32,
        refs_per_prim: f32,
    ) -> Level {
        let mut res = resolution(items.len(), bounds.max - bounds.min, lambda, max_cells);
        let budget = (refs_per_prim as f64 * items.len() as f64) as u64;
        let mut level = loop {
            let level = Level::empty(bounds, res);
            if res == [1, 1, 1] || level.count_references(items) <= budget {
                break level;
            }
            let cells = res.iter().map(|&r| r as u64).product::<u64>();
            res = shrink_to(res, cells / 2);
        };
        level.fill(items);
        level
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.res.iter().map(|&r| r as usize).product()
    }

    /// The flat index of cell (x, y, z).
    #[inline]
    pub fn index(&self, c: [u32; 3]) -> usize {
        c[0] as usize
            + self.res[0] as usize * (c[1] as usize + self.res[1] as usize * c[2] as usize)
    }

    /// The cell coordinates of flat index `i`.
    pub fn coords(&self, i: usize) -> [u32; 3] {
        let (nx, ny) = (self.res[0] as usize, self.res[1] as usize);
        [
            (i % nx) as u32,
            ((i / nx) % ny) as u32,
            (i / (nx * ny)) as u32,
        ]
    }

    /// The box of cell (x, y, z).
    pub fn cell_bounds(&self, c: [u32; 3]) -> Aabb {
        let lo = Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32);
        Aabb {
            min: self.bounds.min + lo * self.cell_size,
            max: self.bounds.min + (lo + Vec3::ONE) * self.cell_size,
        }
    }

    /// The inclusive range of cells a box overlaps, or `None` when it lies
    /// outside the grid. A box face exactly on a cell boundary touches the
    /// cells on both sides.
    #[inline]
    pub fn cell_range(&self, b: &Aabb) -> Option<([u32; 3], [u32; 3])> {
        if b.min.cmpgt(self.bounds.max).any() || b.max.cmplt(self.bounds.min).any() {
            return None;
        }
        let mut lo = [0u32; 3];
        let mut hi = [0u32; 3];
        for a in 0..3 {
            let top = self.res[a] as i64 - 1;
            // `as` saturates, so far-outside values clamp instead of wrapping.
            let l = ((b.min[a] - self.bounds.min[a]) * self.inv_cell_size[a]).floor() as i64;
            let h = ((b.max[a] - self.bounds.min[a]) * self.inv_cell_size[a]).floor() as i64;
            lo[a] = l.clamp(0, top) as u32;
            hi[a] = h.clamp(0, top) as u32;
        }
        Some((lo, hi))
    }

    /// How many references inserting `items` would make.
    pub fn count_references(&self, items: &[(u32, Aabb)]) -> u64 {
        items
            .iter()
            .filter_map(|(_, b)| self.cell_range(b))
            .map(|(lo, hi)| (0..3).map(|a| (hi[a] - lo[a] + 1) as u64).product::<u64>())
            .sum()
    }

    /// Fills the cells: every item is listed in every cell its box overlaps.
    pub fn fill(&mut self, items: &[(u32, Aabb)]) {
        let cells = self.cell_count();
        // Count per cell, prefix-sum into offsets, then scatter.
        let mut counts = vec![0u32; cells + 1];
        let ranges: Vec<_> = items.iter().map(|(_, b)| self.cell_range(b)).collect();
        for (lo, hi) in ranges.iter().flatten() {
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        counts[self.index([x, y, z]) + 1] += 1;
                    }
                }
            }
        }
        for c in 0..cells {
            counts[c + 1] += counts[c];
        }
        let mut cursor = counts.clone();
        let mut indices = vec![0u32; counts[cells] as usize];
        for ((i, _), range) in items.iter().zip(&ranges) {
            let Some((lo, hi)) = range else { continue };
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        let c = self.index([x, y, z]);
                        indices[cursor[c] as usize] = *i;
                        cursor[c] += 1;
                    }
                }
            }
        }
        self.offsets = counts;
        self.indices = indices;
    }

    /// The primitives listed in cell `c`.
    #[inline]
    pub fn prims(&self, c: usize) -> &[u32] {
        &self.indices[self.offsets[c] as usize..self.offsets[c + 1] as usize]
    }

    /// Heap bytes of the cell arrays.
    pub fn memory_bytes(&self) -> usize {
        vec_bytes(&self.offsets) + vec_bytes(&self.indices)
    }

    /// Walks the cells the query's ray crosses, front to back, calling
    /// `visit` on each, until the query is answered or the ray leaves the
    /// grid or its interval.
    #[inline]
    pub fn walk<C: Counter>(
        &self,
        q: &mut Query<'_>,
        counter: &mut C,
        mut visit: impl FnMut(&mut Query<'_>, &mut C, usize),
    ) {
        let Some((t0, t1)) = q.slab.clip(&self.bounds, q.t_min, q.reach()) else {
            return;
        };
        let mut dda = Dda::new(self, q.ray, &q.slab, t0);
        loop {
            counter.node();
            visit(q, counter, self.index(dda.cell));
            if q.done() {
                return;
            }
            let t_exit = dda.t_exit();
            if t_exit >= t1 || q.finished_before(t_exit) || !dda.advance(self) {
                return;
            }
        }
    }
}

/// The state of the 3D-DDA (Amanatides & Woo): the current cell, the step
/// direction per axis and the `t` at which the ray crosses the next
/// boundary on each axis.
pub(crate) struct Dda {
    cell: [u32; 3],
    step: [i32; 3],
    t_next: [f32; 3],
    origin: Vec3,
    inv_dir: Vec3,
}

impl Dda {
    /// Starts at the cell holding the point at `t_enter` (clamped into the
    /// grid, since that point is on or near its boundary).
    fn new(level: &Level, ray: &Ray, slab: &SlabRay, t_enter: f32) -> Dda {
        let p = ray.at(t_enter);
        let mut dda = Dda {
            cell: [0; 3],
            step: [0; 3],
            t_next: [f32::INFINITY; 3],
            origin: slab.origin,
            inv_dir: slab.inv_dir,
        };
        for a in 0..3 {
            let top = level.res[a] as i64 - 1;
            let c = ((p[a] - level.bounds.min[a]) * level.inv_cell_size[a]).floor() as i64;
            dda.cell[a] = c.clamp(0, top) as u32;
            if !slab.parallel[a] {
                dda.step[a] = if ray.direction[a] > 0.0 { 1 } else { -1 };
                dda.t_next[a] = dda.boundary_t(level, a);
            }
        }
        dda
    }

    /// The `t` at which the ray leaves the current cell across axis `a`.
    #[inline]
    fn boundary_t(&self, level: &Level, a: usize) -> f32 {
        let k = self.cell[a] + u32::from(self.step[a] > 0);
        let plane = level.bounds.min[a] + k as f32 * level.cell_size[a];
        (plane - self.origin[a]) * self.inv_dir[a]
    }

    /// The `t` at which the ray leaves the current cell.
    #[inline]
    fn t_exit(&self) -> f32 {
        self.t_next[0].min(self.t_next[1]).min(self.t_next[2])
    }

    /// Steps into the next cell; false when that is outside the grid.
    #[inline]
    fn advance(&mut self, level: &Level) -> bool {
        let a = if self.t_next[0] <= self.t_next[1] {
            if self.t_next[0] <= self.t_next[2] {
                0
            } else {
                2
            }
        } else if self.t_next[1] <= self.t_next[2] {
            1
        } else {
            2
        };
        if self.step[a] == 0 {
            return false; // every t_next is infinite: the ray stays put
        }
        let next = self.cell[a] as i64 + self.step[a] as i64;
        if next < 0 || next >= level.res[a] as i64 {
            return false;
        }
        self.cell[a] = next as u32;
        self.t_next[a] = self.boundary_t(level, a);
        true
    }
}

/// A uniform grid over a set of primitives.
#[derive(Clone, Debug)]
pub struct Grid {
    level: Level,
    scale: f32,
    primitive_count: usize,
    stats: AccelStats,
}

impl Grid {
    /// Builds a grid with the default [`GridOptions`].
    ///
    /// Fails only when there are more primitives than a `u32` can number.
    pub fn build(prims: &dyn Primitives) -> Result<Grid> {
        Grid::build_with(prims, &GridOptions::default())
    }

    /// Builds a grid with the given options; fails on invalid options or
    /// more primitives than a `u32` can number.
    pub fn build_with(prims: &dyn Primitives, options: &GridOptions) -> Result<Grid> {
        options.validate()?;
        let start = Instant::now();
        let prep = prepare(prims)?;
        let bounds = prep.bounds();
        let n = prep.items.len();
        let level = if n == 0 {
            let mut level = Level::empty(
                Aabb {
                    min: Vec3::ZERO,
                    max: Vec3::ONE,
                },
                [1, 1, 1],
            );
            level.fill(&[]);
            level
        } else {
            Level::build(
                &prep.items,
                bounds,
                options.lambda,
                options.max_cells,
                options.max_references_per_primitive,
            )
        };
        let cells = level.cell_count();
        let empty = (0..cells).filter(|&c| level.prims(c).is_empty()).count();
        let stats = AccelStats {
            build_time: start.elapsed(),
            memory_bytes: level.memory_bytes(),
            nodes: cells,
            leaves: cells,
            empty_leaves: empty,
            references: level.indices.len(),
            max_depth: 0,
            skipped: prep.skipped,
        };
        Ok(Grid {
            level,
            scale: super::common::max_abs(&bounds),
            primitive_count: prims.len(),
            stats,
        })
    }

    /// Build time, memory and cell counts.
    pub fn stats(&self) -> AccelStats {
        self.stats
    }

    /// Cells per axis.
    pub fn resolution(&self) -> [u32; 3] {
        self.level.res
    }

    /// The box the cells tile (the primitives' bounds, widened slightly).
    pub fn bounds(&self) -> Aabb {
        self.level.bounds
    }

    /// The box of cell (x, y, z).
    pub fn cell_bounds(&self, cell: [u32; 3]) -> Aabb {
        self.level.cell_bounds(cell)
    }

    /// The primitives listed in cell (x, y, z); empty outside the grid.
    pub fn cell(&self, cell: [u32; 3]) -> &[u32] {
        if (0..3).any(|a| cell[a] >= self.level.res[a]) || self.level.offsets.is_empty() {
            return &[];
        }
        self.level.prims(self.level.index(cell))
    }

    fn query<C: Counter>(
        &self,
        prims: &dyn Primitives,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        any: bool,
        counter: &mut C,
    ) -> Option<Hit> {
        // A different primitive set than the one built over is a caller bug;
        // answer nothing rather than index out of range.
        debug_assert_eq!(prims.len(), self.primitive_count);
        if self.level.indices.is_empty() || prims.len() != self.primitive_count {
            return None;
        }
        let mut q = Query::new(prims, ray, t_min, t_max, any, self.scale)?;
        let level = &self.level;
        level.walk(&mut q, counter, |q, counter, cell| {
            for &i in level.prims(cell) {
                q.test(i, counter);
                if q.done() {
                    return;
                }
            }
        });
        q.best
    }
}

super::common::spatial_queries!(Grid, "cells");
