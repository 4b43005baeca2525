//! The hierarchical (non-uniform) grid: the notes' answer to the "teapot in
//! a stadium" ("we solve it using non-uniform grid cells. (Lots of D'les in
//! a single cell)", "Acceleration Techniques", 1) Grids).
//!
//! Built from a [`Primitives`] set's bounds; consumed by the ray tracer
//! through [`Accel`](super::Accel). Each level is a `grid::Level`, walked by the same
//! 3D-DDA as the uniform grid.
//!
//! # Design
//! - The top level is a uniform grid over the scene (resolution as in
//!   `grid`: λ·N^(1/3) cells along the longest axis).
//! - A cell that lists more than [`HGridOptions::max_leaf`] primitives
//!   (K = 16) gets its own nested grid, over the part of the cell its
//!   primitives occupy (the union of their boxes clipped to the cell, not the
//!   whole cell: a teapot in one cell of a stadium is then resolved at the
//!   first nesting instead of several levels down). Its resolution follows
//!   its own count. The nesting recurses to
//!   [`HGridOptions::max_depth`] levels below the top.
//! - A nested grid is kept only if it pays: the estimated cost of a ray
//!   through it (cells crossed × (one step + mean occupancy)) must be at
//!   most half the cost of testing the cell's list. Cells crossed by many
//!   large primitives (the stadium's walls) do not improve when subdivided —
//!   every sub-cell would list them all — and stay flat.
//! - Memory is bounded: all levels together hold at most
//!   [`HGridOptions::max_references_per_primitive`] references per
//!   primitive. Levels are built breadth first, so if that budget runs out
//!   it is the finest refinements that are not made.
//! - A cell with a nested grid lists no primitive itself: they all live in
//!   the nested grid.
//! - Traversal: a DDA over the level; on entering a cell with a nested grid
//!   the ray is clipped to that grid's box and walked by a nested DDA, with
//!   the same closest-hit bookkeeping and stopping rule (`common`) on every
//!   level, so the answer equals brute force exactly.
//!
//! This is the recursive grid of Jevans & Wyvill (1989) in its simplest form;
//! the notes name only the idea.

use std::collections::VecDeque;
use std::time::Instant;

use glam::Vec3;

use super::common::{
    check_positive, intersection, max_abs, prepare, vec_bytes, widen, AccelStats, Counter, Query,
};
use super::grid::Level;
use crate::geometry::Aabb;
use crate::trace::accel::Primitives;
use crate::trace::{Hit, Ray};
use crate::{Error, Result};

/// No nested grid in this cell.
const NO_CHILD: u32 = u32::MAX;

/// Deepest nesting accepted from options (levels below the top).
pub const MAX_NESTING: u32 = 8;

/// Tuning of the hierarchical grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HGridOptions {
    /// λ of the top level: cells along the longest axis per cube root of the
    /// primitive count.
    pub lambda: f32,
    /// λ of every nested grid, per cube root of its own count.
    pub nested_lambda: f32,
    /// A cell with more primitives than this gets a nested grid (K).
    pub max_leaf: usize,
    /// Levels of nesting below the top level (at most [`MAX_NESTING`]).
    pub max_depth: u32,
    /// Upper limit on the cells of any one level.
    pub max_cells: u32,
    /// Upper limit on references per primitive within one level, on
    /// average; a level is coarsened until it holds.
    pub max_references_per_primitive: f32,
}

impl Default for HGridOptions {
    /// Top λ = 1 (coarser than the uniform grid: the nesting refines where
    /// needed), nested λ = 2, K = 16, 3 levels of nesting, 2^20 cells and 64
    /// references per primitive per level.
    fn default() -> Self {
        HGridOptions {
            lambda: 1.0,
            nested_lambda: 2.0,
            max_leaf: 16,
            max_depth: 3,
            max_cells: 1 << 20,
            max_references_per_primitive: 64.0,
        }
    }
}

impl HGridOptions {
    fn validate(&self) -> Result<()> {
        check_positive("hgrid lambda", self.lambda)?;
        check_positive("hgrid nested_lambda", self.nested_lambda)?;
        check_positive(
            "hgrid max_references_per_primitive",
            self.max_references_per_primitive,
        )?;
        if self.max_cells == 0 {
            return Err(Error::invalid("hgrid max_cells must be at least 1"));
        }
        if self.max_depth > MAX_NESTING {
            return Err(Error::invalid(format!(
                "hgrid max_depth {} exceeds {MAX_NESTING}",
                self.max_depth
            )));
        }
        Ok(())
    }
}

/// One level of the hierarchy: a grid, and per cell the nested level that
/// replaces it.
#[derive(Clone, Debug)]
struct HLevel {
    grid: Level,
    /// Per cell, the index of its nested level or `NO_CHILD`; empty when no
    /// cell of this level is nested.
    child: Vec<u32>,
    depth: u32,
}

/// A hierarchical grid over a set of primitives.
#[derive(Clone, Debug)]
pub struct HGrid {
    /// Level 0 is the top; nested levels follow in build order.
    levels: Vec<HLevel>,
    scale: f32,
    primitive_count: usize,
    stats: AccelStats,
}

/// The state of one build.
struct Builder<'a> {
    options: &'a HGridOptions,
    /// Widened bounds by primitive number.
    boxes: Vec<Aabb>,
    eps: f32,
    levels: Vec<HLevel>,
    /// References stored so far, over all levels.
    references: u64,
    /// Most references allowed over all levels.
    budget: u64,
}

impl Builder<'_> {
    /// Builds the hierarchy under the top level, breadth first (so the
    /// reference budget, if it runs out, is spent on the coarse levels
    /// first, where it helps most).
    fn nest_all(&mut self, top: Level) {
        self.references = top.indices.len() as u64;
        self.levels.push(HLevel {
            grid: top,
            child: Vec::new(),
            depth: 0,
        });
        let mut queue = VecDeque::from([0usize]);
        while let Some(li) = queue.pop_front() {
            let depth = self.levels[li].depth;
            if depth >= self.options.max_depth {
                continue;
            }
            let cells = self.levels[li].grid.cell_count();
            let mut child = vec![NO_CHILD; cells];
            for (c, slot) in child.iter_mut().enumerate() {
                let listed = self.levels[li].grid.prims(c).len();
                if listed <= self.options.max_leaf {
                    continue;
                }
                let Some(nested) = self.nested(&self.levels[li].grid, c) else {
                    continue;
                };
                let added = nested.indices.len() as u64;
                if self.references + added > self.budget {
                    continue;
                }
                self.references = self.references + added - listed as u64;
                *slot = self.levels.len() as u32;
                queue.push_back(self.levels.len());
                self.levels.push(HLevel {
                    grid: nested,
                    child: Vec::new(),
                    depth: depth + 1,
                });
            }
            if child.iter().any(|&ch| ch != NO_CHILD) {
                // The nested levels hold those cells' primitives now.
                let g = &mut self.levels[li].grid;
                let mut offsets = Vec::with_capacity(cells + 1);
                let mut indices = Vec::new();
                offsets.push(0u32);
                for (c, &ch) in child.iter().enumerate() {
                    if ch == NO_CHILD {
                        indices.extend_from_slice(g.prims(c));
                    }
                    offsets.push(indices.len() as u32);
                }
                g.offsets = offsets;
                g.indices = indices;
                self.levels[li].child = child;
            }
        }
    }

    /// The nested grid for cell `c` of `g`, if one pays (see the module doc).
    fn nested(&self, g: &Level, c: usize) -> Option<Level> {
        let listed = g.prims(c);
        let items: Vec<(u32, Aabb)> = listed
            .iter()
            .map(|&i| (i, self.boxes[i as usize]))
            .collect();
        let union = items.iter().fold(Aabb::EMPTY, |acc, (_, b)| acc.union(b));
        let cell = widen(&g.cell_bounds(g.coords(c)), self.eps);
        let bounds = intersection(&union, &cell);
        if bounds.is_empty() || (bounds.max - bounds.min).cmple(Vec3::ZERO).any() {
            return None;
        }
        let nested = Level::build(
            &items,
            bounds,
            self.options.nested_lambda,
            self.options.max_cells,
            self.options.max_references_per_primitive,
        );
        // Estimate what a ray through the cell costs with the nested grid:
        // it crosses about half the sum of the resolutions in cells, each
        // costing a step (half a test) plus its mean occupancy. Keep the
        // grid only if that is at most half of testing the cell's list.
        let crossed = nested.res.iter().sum::<u32>() as f64 / 2.0;
        let mean = nested.indices.len() as f64 / nested.cell_count() as f64;
        let nested_cost = crossed * (mean + 0.5);
        (nested.cell_count() > 1 && nested_cost * 2.0 <= listed.len() as f64).then_some(nested)
    }
}

impl HGrid {
    /// Builds a hierarchical grid with the default [`HGridOptions`].
    ///
    /// Fails only when there are more primitives than a `u32` can number.
    pub fn build(prims: &dyn Primitives) -> Result<HGrid> {
        HGrid::build_with(prims, &HGridOptions::default())
    }

    /// Builds a hierarchical grid with the given options; fails on invalid
    /// options or more primitives than a `u32` can number.
    pub fn build_with(prims: &dyn Primitives, options: &HGridOptions) -> Result<HGrid> {
        options.validate()?;
        let start = Instant::now();
        let prep = prepare(prims)?;
        let bounds = prep.bounds();
        let mut boxes = vec![Aabb::EMPTY; prims.len()];
        for (i, b) in &prep.items {
            boxes[*i as usize] = *b;
        }
        let mut builder = Builder {
            options,
            boxes,
            eps: prep.eps,
            levels: Vec::new(),
            references: 0,
            budget: (options.max_references_per_primitive as f64 * prep.items.len() as f64) as u64,
        };
        if !prep.items.is_empty() {
            let top = Level::build(
                &prep.items,
                bounds,
                options.lambda,
                options.max_cells,
                options.max_references_per_primitive,
            );
            builder.nest_all(top);
        }
        let levels = builder.levels;
        let mut stats = AccelStats {
            skipped: prep.skipped,
            ..AccelStats::default()
        };
        for l in &levels {
            let cells = l.grid.cell_count();
            stats.nodes += cells;
            stats.references += l.grid.indices.len();
            stats.memory_bytes += l.grid.memory_bytes() + vec_bytes(&l.child);
            stats.max_depth = stats.max_depth.max(l.depth);
            for c in 0..cells {
                if !matches!(l.child.get(c), Some(&ch) if ch != NO_CHILD) {
                    stats.leaves += 1;
                    if l.grid.prims(c).is_empty() {
                        stats.empty_leaves += 1;
                    }
                }
            }
        }
        stats.memory_bytes += vec_bytes(&levels);
        stats.build_time = start.elapsed();
        Ok(HGrid {
            levels,
            scale: max_abs(&bounds),
            primitive_count: prims.len(),
            stats,
        })
    }

    /// Build time, memory and cell counts (over all levels); `max_depth` is
    /// the deepest nesting made.
    pub fn stats(&self) -> AccelStats {
        self.stats
    }

    /// The number of grid levels (the top one and every nested grid).
    pub fn level_count(&self) -> usize {
        self.levels.len()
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
        debug_assert_eq!(prims.len(), self.primitive_count);
        if self.levels.is_empty() || prims.len() != self.primitive_count {
            return None;
        }
        let mut q = Query::new(prims, ray, t_min, t_max, any, self.scale)?;
        self.walk(0, &mut q, counter);
        q.best
    }

    /// Walks level `li`, descending into nested levels as their cells are
    /// entered.
    fn walk<C: Counter>(&self, li: usize, q: &mut Query<'_>, counter: &mut C) {
        let level = &self.levels[li];
        level
            .grid
            .walk(q, counter, |q, counter, cell| match level.child.get(cell) {
                Some(&ch) if ch != NO_CHILD => self.walk(ch as usize, q, counter),
                _ => {
                    for &i in level.grid.prims(cell) {
                        q.test(i, counter);
                        if q.done() {
                            return;
                        }
                    }
                }
            });
    }
}

super::common::spatial_queries!(HGrid, "cells");
