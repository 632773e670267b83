//! The reach workspace as a 3-D grid MDP: cells, the 27 moves, deterministic transitions.
//!
//! Contract: [`Grid::covering`] spans the given points plus a margin of cells; cells are indexed
//! x fastest, then y, then z. Action `a` moves by `ACTIONS[a]` cells (26 neighbours and stay,
//! [`STAY`]); a move that would leave the grid is not available ([`Grid::next`] is `None`).
//! [`Grid::cell_of`] clamps points outside the grid to its border cells. [`Grid::path`] turns a
//! sequence of positions into a cell path in which consecutive cells are neighbours (gaps are
//! filled by moving each axis one cell toward the next point's cell at a time, a shortest path in
//! moves) and no cell repeats twice in a row.

use super::IrlError;

/// The 27 moves (dx, dy, dz) in cells; [`STAY`] is (0, 0, 0).
pub const ACTIONS: [[i32; 3]; 27] = {
    let mut a = [[0i32; 3]; 27];
    let mut i = 0;
    while i < 27 {
        a[i] = [
            (i % 3) as i32 - 1,
            (i / 3 % 3) as i32 - 1,
            (i / 9) as i32 - 1,
        ];
        i += 1;
    }
    a
};

/// The index of the stay action in [`ACTIONS`].
pub const STAY: usize = 13;

/// Grid settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridConfig {
    /// Edge of a cell (m).
    pub resolution: f64,
    /// Cells added around the points the grid must cover, on every side.
    pub margin_cells: usize,
}

impl Default for GridConfig {
    fn default() -> Self {
        Self {
            resolution: 0.02,
            margin_cells: 2,
        }
    }
}

/// A 3-D grid with precomputed transitions.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    origin: [f64; 3],
    resolution: f64,
    dims: [usize; 3],
    next: Vec<[u32; 27]>,
}

const NONE: u32 = u32::MAX;

impl Grid {
    /// A grid of `dims` cells of edge `resolution` whose first cell's corner is `origin`.
    pub fn new(origin: [f64; 3], resolution: f64, dims: [usize; 3]) -> Result<Self, IrlError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(IrlError::bad(
                "grid.resolution",
                format!("{resolution}: expected a positive length"),
            ));
        }
        let n = dims[0] * dims[1] * dims[2];
        if n == 0 || n > 4_000_000 {
            return Err(IrlError::bad(
                "grid.resolution",
                format!("{dims:?} cells ({n}): expected 1 to 4 000 000 cells"),
            ));
        }
        let mut g = Self {
            origin,
            resolution,
            dims,
            next: Vec::new(),
        };
        g.next = (0..n)
            .map(|s| {
                let c = g.coords(s);
                let mut row = [NONE; 27];
                for (a, d) in ACTIONS.iter().enumerate() {
                    let to = [
                        c[0] as i64 + d[0] as i64,
                        c[1] as i64 + d[1] as i64,
                        c[2] as i64 + d[2] as i64,
                    ];
                    if (0..3).all(|k| to[k] >= 0 && (to[k] as usize) < dims[k]) {
                        row[a] = g.index([to[0] as usize, to[1] as usize, to[2] as usize]) as u32;
                    }
                }
                row
            })
            .collect();
        Ok(g)
    }

    /// The grid spanning `points` plus the configured margin.
    pub fn covering(points: &[[f64; 3]], cfg: &GridConfig) -> Result<Self, IrlError> {
        if points.is_empty() || points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(IrlError::bad(
                "grid",
                "needs at least one point, all finite, to cover",
            ));
        }
        let r = cfg.resolution;
        if !(r.is_finite() && r > 0.0) {
            return Err(IrlError::bad(
                "grid.resolution",
                format!("{r}: expected a positive length"),
            ));
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let m = cfg.margin_cells as f64 * r;
        let origin = [lo[0] - m, lo[1] - m, lo[2] - m];
        let dims = [0, 1, 2].map(|k| (((hi[k] + m - origin[k]) / r).floor() as usize + 1).max(1));
        Self::new(origin, r, dims)
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.next.len()
    }

    /// Whether the grid has no cells (never: constructors refuse it).
    pub fn is_empty(&self) -> bool {
        self.next.is_empty()
    }

    /// Cells per axis.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Edge of a cell (m).
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Corner of the first cell (m).
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// Index of the cell at integer coordinates `c`.
    pub fn index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Integer coordinates of cell `s`.
    pub fn coords(&self, s: usize) -> [usize; 3] {
        [
            s % self.dims[0],
            s / self.dims[0] % self.dims[1],
            s / (self.dims[0] * self.dims[1]),
        ]
    }

    /// Centre of cell `s` (m).
    pub fn centre(&self, s: usize) -> [f64; 3] {
        let c = self.coords(s);
        [0, 1, 2].map(|k| self.origin[k] + (c[k] as f64 + 0.5) * self.resolution)
    }

    /// The cell containing `p`, clamped to the grid.
    pub fn cell_of(&self, p: &[f64]) -> usize {
        let c = [0, 1, 2].map(|k| {
            let i = ((p[k] - self.origin[k]) / self.resolution).floor();
            if i.is_finite() {
                (i.max(0.0) as usize).min(self.dims[k] - 1)
            } else {
                0
            }
        });
        self.index(c)
    }

    /// The cell action `a` leads to from `s`, if the move stays in the grid.
    pub fn next(&self, s: usize, a: usize) -> Option<usize> {
        let n = self.next[s][a];
        (n != NONE).then_some(n as usize)
    }

    /// The action that moves from `s` to the neighbouring (or same) cell `to`, if there is one.
    pub fn action_between(&self, s: usize, to: usize) -> Option<usize> {
        let (a, b) = (self.coords(s), self.coords(to));
        let d = [0, 1, 2].map(|k| b[k] as i64 - a[k] as i64);
        d.iter()
            .all(|v| v.abs() <= 1)
            .then(|| ((d[0] + 1) + 3 * (d[1] + 1) + 9 * (d[2] + 1)) as usize)
    }

    /// Length of move `a` (m).
    pub fn step_length(&self, a: usize) -> f64 {
        let d = ACTIONS[a];
        self.resolution * ((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) as f64).sqrt()
    }

    /// Appends to `path` the cells from its last cell to `to`, one move at a time (each axis one
    /// cell toward `to` per move); starts the path at `to` if it is empty.
    pub fn extend_path(&self, path: &mut Vec<usize>, to: usize) {
        let Some(&last) = path.last() else {
            path.push(to);
            return;
        };
        let b = self.coords(to);
        let mut c = self.coords(last);
        while c != b {
            for k in 0..3 {
                if c[k] < b[k] {
                    c[k] += 1;
                } else if c[k] > b[k] {
                    c[k] -= 1;
                }
            }
            path.push(self.index(c));
        }
    }

    /// The cell path of a sequence of positions; see the module docs.
    pub fn path<'a>(&self, points: impl IntoIterator<Item = &'a [f64]>) -> Vec<usize> {
        let mut path = Vec::new();
        for p in points {
            self.extend_path(&mut path, self.cell_of(p));
        }
        path
    }
}
