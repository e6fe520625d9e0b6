//! The inflated occupancy grid and its cell conventions (docs/method.md §8).
//!
//! Cells are indexed row-major from the bottom-left (row 0 = smallest y); the file
//! loader flips map_server's top-first image rows into this order, so everything in
//! the core reads in map coordinates.

use nalgebra::Point2;

/// State of one cell as read from the map image (map_server trinary thresholds).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellState {
    Free,
    Occupied,
    Unknown,
}

/// Index of a cell, row-major from the bottom-left.
pub type Cell = usize;

/// Default inflation radius, metres (docs/method.md §8).
pub const DEFAULT_INFLATION_RADIUS: f64 = 0.30;

/// A static occupancy grid after inflation: a cell is either free or blocked.
#[derive(Debug, Clone)]
pub struct OccupancyGrid {
    width: usize,
    height: usize,
    resolution: f64,
    origin: Point2<f64>,
    free: Vec<bool>,
}

/// What is wrong with the numbers a grid is built from.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GridError {
    #[error("resolution must be a positive finite number, got {0}")]
    BadResolution(f64),
    #[error("origin must be finite")]
    BadOrigin,
    #[error("inflation radius must be a non-negative finite number, got {0}")]
    BadInflation(f64),
    #[error("grid is {width}×{height} but {cells} cell states were given")]
    SizeMismatch { width: usize, height: usize, cells: usize },
    #[error("grid is empty")]
    Empty,
}

/// The eight moves: (dx, dy, diagonal).
pub const MOVES: [(i64, i64, bool); 8] = [
    (1, 0, false),
    (-1, 0, false),
    (0, 1, false),
    (0, -1, false),
    (1, 1, true),
    (1, -1, true),
    (-1, 1, true),
    (-1, -1, true),
];

impl OccupancyGrid {
    /// Builds the grid from cell states (bottom row first): occupied and unknown cells are
    /// blocked, then every cell whose centre lies within `inflation_radius` of a blocked
    /// cell's centre is blocked too.
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: Point2<f64>,
        states: &[CellState],
        inflation_radius: f64,
    ) -> Result<Self, GridError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(GridError::BadResolution(resolution));
        }
        if !(origin.x.is_finite() && origin.y.is_finite()) {
            return Err(GridError::BadOrigin);
        }
        if !(inflation_radius.is_finite() && inflation_radius >= 0.0) {
            return Err(GridError::BadInflation(inflation_radius));
        }
        if width == 0 || height == 0 {
            return Err(GridError::Empty);
        }
        if states.len() != width * height {
            return Err(GridError::SizeMismatch { width, height, cells: states.len() });
        }
        let blocked: Vec<bool> = states.iter().map(|s| *s != CellState::Free).collect();
        let free = inflate(width, height, &blocked, inflation_radius / resolution);
        Ok(Self { width, height, resolution, origin, free })
    }

    /// [`Self::new`] with each cell's state given by `state(col, row)` (row 0 at the bottom).
    pub fn from_fn(
        width: usize,
        height: usize,
        resolution: f64,
        origin: Point2<f64>,
        inflation_radius: f64,
        state: impl Fn(usize, usize) -> CellState,
    ) -> Result<Self, GridError> {
        let states: Vec<CellState> = (0..width * height).map(|i| state(i % width, i / width)).collect();
        Self::new(width, height, resolution, origin, &states, inflation_radius)
    }

    /// A free `width` × `height` rectangle enclosed by a wall one cell thick, its lower-left
    /// corner at the origin: the rooms of tests and examples.
    pub fn walled(width: usize, height: usize, resolution: f64, inflation_radius: f64) -> Result<Self, GridError> {
        Self::from_fn(width, height, resolution, Point2::new(0.0, 0.0), inflation_radius, |c, r| {
            if c == 0 || r == 0 || c == width - 1 || r == height - 1 {
                CellState::Occupied
            } else {
                CellState::Free
            }
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    pub fn resolution(&self) -> f64 {
        self.resolution
    }
    pub fn origin(&self) -> Point2<f64> {
        self.origin
    }
    pub fn len(&self) -> usize {
        self.free.len()
    }
    pub fn is_empty(&self) -> bool {
        self.free.is_empty()
    }
    pub fn is_free(&self, c: Cell) -> bool {
        self.free[c]
    }
    pub fn free_cells(&self) -> impl Iterator<Item = Cell> + '_ {
        self.free.iter().enumerate().filter(|(_, f)| **f).map(|(i, _)| i)
    }
    pub fn free_count(&self) -> usize {
        self.free.iter().filter(|f| **f).count()
    }

    /// The map's extent: lower-left and upper-right corners.
    pub fn bounds(&self) -> (Point2<f64>, Point2<f64>) {
        let max = Point2::new(
            self.origin.x + self.width as f64 * self.resolution,
            self.origin.y + self.height as f64 * self.resolution,
        );
        (self.origin, max)
    }

    pub fn contains(&self, p: Point2<f64>) -> bool {
        self.cell_at(p).is_some()
    }

    pub fn col_row(&self, c: Cell) -> (usize, usize) {
        (c % self.width, c / self.width)
    }
    pub fn cell(&self, col: usize, row: usize) -> Cell {
        row * self.width + col
    }

    /// The cell containing `p`, if `p` is on the map.
    pub fn cell_at(&self, p: Point2<f64>) -> Option<Cell> {
        let fx = (p.x - self.origin.x) / self.resolution;
        let fy = (p.y - self.origin.y) / self.resolution;
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (col, row) = (fx.floor() as usize, fy.floor() as usize);
        (col < self.width && row < self.height).then(|| self.cell(col, row))
    }

    /// Centre of a cell in map coordinates.
    pub fn center(&self, c: Cell) -> Point2<f64> {
        let (col, row) = self.col_row(c);
        Point2::new(
            self.origin.x + (col as f64 + 0.5) * self.resolution,
            self.origin.y + (row as f64 + 0.5) * self.resolution,
        )
    }

    /// The neighbour of `c` one move `(dx, dy)` away, if it is on the map.
    pub fn offset(&self, c: Cell, dx: i64, dy: i64) -> Option<Cell> {
        let (col, row) = self.col_row(c);
        let (nc, nr) = (col as i64 + dx, row as i64 + dy);
        (nc >= 0 && nr >= 0 && (nc as usize) < self.width && (nr as usize) < self.height)
            .then(|| self.cell(nc as usize, nr as usize))
    }

    /// Free 8-connected neighbours of a free cell with their move cost in metres. A
    /// diagonal move is allowed only when both cells it cuts past are free (§8).
    pub(crate) fn neighbors(&self, c: Cell) -> impl Iterator<Item = (Cell, f64)> + '_ {
        let diag = self.resolution * std::f64::consts::SQRT_2;
        MOVES.iter().filter_map(move |&(dx, dy, diagonal)| {
            let n = self.offset(c, dx, dy)?;
            if !self.free[n] {
                return None;
            }
            if diagonal {
                let a = self.offset(c, dx, 0)?;
                let b = self.offset(c, 0, dy)?;
                if !(self.free[a] && self.free[b]) {
                    return None;
                }
                Some((n, diag))
            } else {
                Some((n, self.resolution))
            }
        })
    }

    /// The free cell nearest `p` within `radius` metres, by distance from cell centre to
    /// `p`, ties to the lower row-major index; the cell containing `p` when it is free (§8).
    pub fn nearest_free(&self, p: Point2<f64>, radius: f64) -> Option<Cell> {
        self.nearest_free_where(p, radius, |_| true)
    }

    /// [`OccupancyGrid::nearest_free`] among the free cells that `keep` accepts.
    pub(crate) fn nearest_free_where(&self, p: Point2<f64>, radius: f64, keep: impl Fn(Cell) -> bool) -> Option<Cell> {
        if let Some(c) = self.cell_at(p) {
            if self.free[c] && keep(c) {
                return Some(c);
            }
        }
        let fx = (p.x - self.origin.x) / self.resolution - 0.5;
        let fy = (p.y - self.origin.y) / self.resolution - 0.5;
        let r = radius / self.resolution;
        let lo_c = ((fx - r).floor().max(0.0)) as usize;
        let lo_r = ((fy - r).floor().max(0.0)) as usize;
        let hi_c = (fx + r).ceil().min(self.width as f64 - 1.0);
        let hi_r = (fy + r).ceil().min(self.height as f64 - 1.0);
        if hi_c < 0.0 || hi_r < 0.0 {
            return None;
        }
        let mut best: Option<(f64, Cell)> = None;
        for row in lo_r..=hi_r as usize {
            for col in lo_c..=hi_c as usize {
                let c = self.cell(col, row);
                if !self.free[c] || !keep(c) {
                    continue;
                }
                let d = nalgebra::distance(&self.center(c), &p);
                // Row-major scan order makes the first of equal distances the lowest index.
                if d <= radius && best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, c));
                }
            }
        }
        best.map(|(_, c)| c)
    }
}

/// Blocks every cell within `radius_cells` (centre to centre) of a blocked cell.
fn inflate(width: usize, height: usize, blocked: &[bool], radius_cells: f64) -> Vec<bool> {
    let mut free: Vec<bool> = blocked.iter().map(|b| !b).collect();
    // 0.30 / 0.05 is 5.999…: without the epsilon the disc would lose its outer ring.
    let r = (radius_cells + 1e-9).floor() as i64;
    let r2 = radius_cells * radius_cells + 1e-9;
    let disc: Vec<(i64, i64)> = (-r..=r)
        .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
        .filter(|&(dx, dy)| (dx * dx + dy * dy) as f64 <= r2)
        .collect();
    if disc.len() <= 1 {
        return free;
    }
    for row in 0..height {
        for col in 0..width {
            if !blocked[row * width + col] {
                continue;
            }
            // Interior obstacle cells inflate nothing new: skip those whose 4 neighbours are blocked.
            let is_edge = [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)].iter().any(|&(dx, dy)| {
                let (c, r) = (col as i64 + dx, row as i64 + dy);
                c >= 0
                    && r >= 0
                    && (c as usize) < width
                    && (r as usize) < height
                    && !blocked[r as usize * width + c as usize]
            });
            if !is_edge {
                continue;
            }
            for &(dx, dy) in &disc {
                let (c, r) = (col as i64 + dx, row as i64 + dy);
                if c >= 0 && r >= 0 && (c as usize) < width && (r as usize) < height {
                    free[r as usize * width + c as usize] = false;
                }
            }
        }
    }
    free
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A grid from ASCII art, top row first as on paper: `#` occupied, `?` unknown, `.` free.
    pub fn grid_from_ascii(art: &str, resolution: f64, inflation: f64) -> OccupancyGrid {
        let rows: Vec<&str> = art.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
        let (w, h) = (rows[0].len(), rows.len());
        let mut states = Vec::with_capacity(w * h);
        for line in rows.iter().rev() {
            for ch in line.chars() {
                states.push(match ch {
                    '#' => CellState::Occupied,
                    '?' => CellState::Unknown,
                    _ => CellState::Free,
                });
            }
        }
        OccupancyGrid::new(w, h, resolution, Point2::new(0.0, 0.0), &states, inflation).unwrap()
    }

    #[test]
    fn inflation_blocks_cells_within_radius_centre_to_centre() {
        // One occupied cell in the middle of a 7×7 free grid, radius 2 cells.
        let g = grid_from_ascii(".......\n.......\n.......\n...#...\n.......\n.......\n.......", 1.0, 2.0);
        let centre = g.cell(3, 3);
        for c in 0..g.len() {
            let d = nalgebra::distance(&g.center(c), &g.center(centre));
            assert_eq!(g.is_free(c), d > 2.0 + 1e-9, "cell {:?} at distance {d}", g.col_row(c));
        }
        // (1,1) offset is √2 ≤ 2: blocked; (2,1) is √5 > 2: free.
        assert!(!g.is_free(g.cell(4, 4)));
        assert!(g.is_free(g.cell(5, 4)));
    }

    #[test]
    fn inflation_of_0_30_m_at_0_05_m_reaches_six_cells() {
        let mut art = vec![".".repeat(15); 15];
        art[7].replace_range(7..8, "#");
        let g = grid_from_ascii(&art.join("\n"), 0.05, 0.30);
        assert!(!g.is_free(g.cell(13, 7)), "6 cells = 0.30 m along the axis is blocked");
        assert!(g.is_free(g.cell(14, 7)), "7 cells = 0.35 m is free");
    }

    #[test]
    fn unknown_is_blocked_and_rows_are_bottom_first() {
        let g = grid_from_ascii("?..\n...", 1.0, 0.0);
        // The `?` is on the top row, i.e. row 1 in map order.
        assert!(!g.is_free(g.cell(0, 1)));
        assert!(g.is_free(g.cell(0, 0)));
        assert_eq!(g.cell_at(Point2::new(0.5, 1.5)), Some(g.cell(0, 1)));
    }

    #[test]
    fn diagonal_moves_do_not_cut_corners() {
        let g = grid_from_ascii("..\n#.", 1.0, 0.0);
        // From (0,1) top-left to (1,0) bottom-right cuts past (0,0) which is occupied.
        let from = g.cell(0, 1);
        let ns: Vec<Cell> = g.neighbors(from).map(|(c, _)| c).collect();
        assert!(!ns.contains(&g.cell(1, 0)));
        assert!(ns.contains(&g.cell(1, 1)));
    }

    #[test]
    fn nearest_free_ties_go_to_lower_index() {
        // Blocked centre cell, four free 4-neighbours at equal distance: the lowest index is (1,0).
        let g = grid_from_ascii("#.#\n.#.\n#.#", 1.0, 0.0);
        let p = g.center(g.cell(1, 1));
        assert_eq!(g.nearest_free(p, 1.0), Some(g.cell(1, 0)));
        assert_eq!(g.nearest_free(p, 0.9), None);
    }
}
