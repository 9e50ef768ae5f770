//! Culling by frustum: the planes through the eye along the frame's 8-pixel block boundaries,
//! made once per frame, so a tile or block asks cheaply whether it can see the scene at all and
//! which parts of the tree it needs (see [`CullTree`](crate::sdf::CullTree)).

use super::tiling::BLOCK;
use crate::camera::RayGen;
use crate::sdf::{Frustum, Plane};
use glam::DVec3;

/// Block boundaries every [`BLOCK`] pixels: the planes through the eye, each oriented
/// towards larger x (columns) or larger y (rows), grown by the slack, and the far plane.
#[derive(Debug, Default)]
pub(crate) struct FramePlanes {
    cols: Vec<Plane>,
    rows: Vec<Plane>,
    far: Option<Plane>,
    slack: f64,
    /// Per block column and block row: whether its slab can see the scene ([`mark`](Self::mark)).
    col_sees: Vec<bool>,
    row_sees: Vec<bool>,
}

impl FramePlanes {
    /// Refills the planes for a `width × height` frame of `rays`, seen from `eye` (camera-
    /// relative), out to `max_dist`; allocates only when the frame grows.
    pub fn refill(&mut self, rays: &RayGen, eye: DVec3, (width, height): (usize, usize), max_dist: f64, slack: f64) {
        let (w, h) = (width as f64, height as f64);
        let (cx, cy) = (w * 0.5, h * 0.5);
        self.slack = slack;
        // What the old planes marked no longer holds (see `mark`).
        self.col_sees.clear();
        self.row_sees.clear();
        self.cols.clear();
        self.cols.extend((0..=width.div_ceil(BLOCK)).map(|i| {
            let x = (i * BLOCK) as f64 - 0.5;
            Plane::through(eye, rays.dir(x, -0.5), rays.dir(x, h - 0.5), rays.dir(x + 1.0, cy))
        }));
        self.rows.clear();
        self.rows.extend((0..=height.div_ceil(BLOCK)).map(|i| {
            let y = (i * BLOCK) as f64 - 0.5;
            Plane::through(eye, rays.dir(-0.5, y), rays.dir(w - 0.5, y), rays.dir(cx, y + 1.0))
        }));
        let forward = rays.dir(cx - 0.5, cy - 0.5);
        // t·(d·f) ≤ t ≤ max_dist for every ray point marched.
        self.far = Some(Plane { n: -forward, d: forward.dot(eye) + max_dist });
    }

    /// Marks which block columns and block rows can see the scene by `visible` (the scene's root
    /// box against a slab's two planes): a block or tile outside a slab that can is culled with
    /// a lookup. The tiles of a frame asked the same of each column once per band, and of the 81 %
    /// of Part 6's 1080p tiles that see nothing each made and tested its whole frustum (1.4
    /// thread-ms of a 34 thread-ms frame between them, live tiles included).
    pub fn mark(&mut self, visible: impl Fn(&Frustum) -> bool) {
        let slack = self.slack;
        let slab = |w: &[Plane]| {
            let mut planes = [Plane::EVERYWHERE; 6];
            planes[0] = w[0].grown(slack);
            planes[1] = flipped(w[1]).grown(slack);
            visible(&Frustum { planes })
        };
        // Refilled in place, as the planes are: a window's frames allocate nothing.
        self.col_sees.clear();
        self.col_sees.extend(self.cols.windows(2).map(slab));
        self.row_sees.clear();
        self.row_sees.extend(self.rows.windows(2).map(slab));
    }

    /// Whether block column `bx` can see the scene (see [`mark`](Self::mark)).
    #[inline]
    pub fn column_sees(&self, bx: usize) -> bool {
        self.col_sees.get(bx).copied().unwrap_or(true)
    }

    /// Whether block row `by` can see the scene (see [`mark`](Self::mark)).
    #[inline]
    pub fn row_sees(&self, by: usize) -> bool {
        self.row_sees.get(by).copied().unwrap_or(true)
    }

    /// The slack the planes were grown by.
    pub fn slack(&self) -> f64 {
        self.slack
    }

    /// The frustum of the pixels in block columns `bx0..bx1` and block rows `by0..by1`, grown by
    /// the slack.
    #[inline]
    pub fn frustum(&self, (bx0, bx1): (usize, usize), (by0, by1): (usize, usize)) -> Frustum {
        let far = self.far.unwrap_or(Plane { n: DVec3::ZERO, d: 1.0 });
        Frustum {
            planes: [
                self.cols[bx0],
                flipped(self.cols[bx1]),
                self.rows[by0],
                flipped(self.rows[by1]),
                far,
                Plane::EVERYWHERE,
            ]
            .map(|p| p.grown(self.slack)),
        }
    }
}

/// The half-space on the other side of `p`'s plane.
#[inline]
fn flipped(p: Plane) -> Plane {
    Plane { n: -p.n, d: -p.d }
}
