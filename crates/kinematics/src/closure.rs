//! Loop closures on a kinematic tree: the cut constraints `Φ(q) = 0` that
//! close a tree's loops, in the tree's own coordinates
//! (`shared/spec/closed-loops.md`).
//!
//! A closed chain is cut open at one joint per loop; the tree that remains
//! carries the coordinates, and each cut joint becomes rows of `Φ(q) = 0`.
//! With `G = Φ_q` (per unit of the generalized velocities `v`, as the
//! velocity transformation's `T` is) the velocity and acceleration
//! conditions are
//!
//! ```text
//! G v = 0,        G v̇ + b(q, v) = 0,
//! ```
//!
//! `b = Ġ v` being the constraint's acceleration with `v̇ = 0`: a point's
//! velocity-product acceleration, from the same outward recursion (Eq. 30)
//! as the bodies'.

use nalgebra::{DMatrix, Vector3};

use crate::{BodyAcceleration, JointKind, KinematicState, KinematicTree};

/// A point on a body of the tree, or on the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attachment {
    /// The body, `None` for the ground (the world frame).
    pub body: Option<usize>,
    /// The point in the body's frame (the world's for the ground).
    pub point: Vector3<f64>,
}

/// What a cut joint holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CutKind {
    /// The two points coincide: three rows in 3-D (a spherical joint), two
    /// in a planar model (where it is the planar revolute joint).
    Coincident,
    /// The points stay `length` apart (a massless link with ball ends): one
    /// row, `Φ = (|e|² − L²) / (2L)` with `e = p_B − p_A`, which is
    /// `|e| − L` to first order and has a polynomial derivative.
    Distance {
        /// The link's length `L`, m.
        length: f64,
    },
}

/// One cut constraint between two attachments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CutConstraint {
    /// What the cut holds.
    pub kind: CutKind,
    /// The first point.
    pub a: Attachment,
    /// The second point.
    pub b: Attachment,
}

/// Every cut of a tree and, for a mechanism or a test rig, the basebody held
/// to the ground: the rows of `Φ(q) = 0`, in order (the held basebody's
/// first, then each cut's).
#[derive(Debug, Clone, PartialEq)]
pub struct Closure {
    cuts: Vec<CutConstraint>,
    /// Rows of each cut, in order.
    cut_rows: Vec<usize>,
    /// Rows that hold the basebody: its velocities' count, or 0.
    held: usize,
    /// Rows of a coincidence: 2 in the plane, 3 in space.
    point_rows: usize,
}

/// The number of rows of `Φ` a [`Closure`] would have.
fn rows_of(kind: CutKind, point_rows: usize) -> usize {
    match kind {
        CutKind::Coincident => point_rows,
        CutKind::Distance { .. } => 1,
    }
}

impl Closure {
    /// The closure of `tree` by `cuts`, with the basebody held to the ground
    /// when `hold_basebody`; `planar` for a model in the X-Y plane (a
    /// coincidence is then two rows).
    pub fn new(
        tree: &KinematicTree,
        cuts: Vec<CutConstraint>,
        hold_basebody: bool,
        planar: bool,
    ) -> Self {
        let point_rows = if planar { 2 } else { 3 };
        let cut_rows = cuts.iter().map(|c| rows_of(c.kind, point_rows)).collect();
        let held = if hold_basebody { tree.basebody().nv() } else { 0 };
        Self { cuts, cut_rows, held, point_rows }
    }

    /// No cut and a free basebody: a tree.
    pub fn is_empty(&self) -> bool {
        self.rows() == 0
    }

    /// The cut constraints.
    pub fn cuts(&self) -> &[CutConstraint] {
        &self.cuts
    }

    /// The rows that hold the basebody (0 when it moves freely).
    pub fn held_rows(&self) -> usize {
        self.held
    }

    /// The rows of cut `k`.
    pub fn cut_rows(&self, k: usize) -> usize {
        self.cut_rows[k]
    }

    /// The number of rows of `Φ`.
    pub fn rows(&self) -> usize {
        self.held + self.cut_rows.iter().sum::<usize>()
    }

    /// `Φ(q)` into `out` (length [`rows`](Self::rows)), after
    /// [`KinematicTree::update_positions`]. A held basebody's rows are its
    /// origin and its rotation vector (for a planar one `x, y, θ`).
    ///
    /// # Panics
    /// If `out` has the wrong length.
    pub fn residual(&self, tree: &KinematicTree, state: &KinematicState, out: &mut [f64]) {
        assert_eq!(out.len(), self.rows(), "one residual per row");
        let (held, cuts) = out.split_at_mut(self.held);
        if self.held > 0 {
            let b = state.body(0);
            let w = &b.rotation;
            // The rotation vector's first-order form, exact at zero.
            let turn =
                Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)])
                    * 0.5;
            let base = tree.basebody();
            for (k, r) in held.iter_mut().enumerate() {
                let (linear, angular) = base.motion_column(w, k);
                *r = linear.dot(&b.origin) + angular.dot(&turn);
            }
        }
        let mut row = 0;
        for (cut, &n) in self.cuts.iter().zip(&self.cut_rows) {
            let e = point(state, &cut.b) - point(state, &cut.a);
            let r = &mut cuts[row..row + n];
            match cut.kind {
                CutKind::Coincident => r.copy_from_slice(&e.as_slice()[..n]),
                CutKind::Distance { length } => {
                    r[0] = (e.norm_squared() - length * length) / (2.0 * length);
                }
            }
            row += n;
        }
    }

    /// `G = Φ_q` per unit of the generalized velocities into `out`
    /// ([`rows`](Self::rows) × [`KinematicTree::nv`]), after
    /// [`KinematicTree::update_positions`]: each point's column of joint
    /// `j` on its path is `U_j × (p − r_j)` (revolute) or `U_j`
    /// (translational), as in `T` (Eq. 23) with the point for the mass
    /// centre.
    ///
    /// # Panics
    /// If `out` has the wrong shape.
    pub fn jacobian(&self, tree: &KinematicTree, state: &KinematicState, out: &mut DMatrix<f64>) {
        assert_eq!(out.shape(), (self.rows(), tree.nv()), "rows × velocities");
        out.fill(0.0);
        // The held rows measure the basebody's motion along its own
        // velocity directions, `S_Bᵀ S_B = 1`: the identity.
        for k in 0..self.held {
            out[(k, k)] = 1.0;
        }
        let mut row = self.held;
        for (cut, &n) in self.cuts.iter().zip(&self.cut_rows) {
            let e = point(state, &cut.b) - point(state, &cut.a);
            let direction = match cut.kind {
                CutKind::Coincident => None,
                CutKind::Distance { length } => Some(e / length),
            };
            for (attachment, sign) in [(&cut.b, 1.0), (&cut.a, -1.0)] {
                let Some(body) = attachment.body else { continue };
                let p = point(state, attachment);
                each_column(tree, state, body, &p, |c, velocity| {
                    let velocity = velocity * sign;
                    match direction {
                        None => {
                            for (r, x) in velocity.iter().take(n).enumerate() {
                                out[(row + r, c)] += x;
                            }
                        }
                        Some(d) => out[(row, c)] += d.dot(&velocity),
                    }
                });
            }
            row += n;
        }
    }

    /// `b = Ġ v` into `out` (length [`rows`](Self::rows)), after
    /// [`KinematicTree::update`]: `Φ̈ = G v̇ + b`. `scratch` holds one
    /// [`BodyAcceleration`] per body (the velocity-product accelerations).
    ///
    /// # Panics
    /// If `out` or `scratch` has the wrong length.
    pub fn velocity_product(
        &self,
        tree: &KinematicTree,
        state: &KinematicState,
        scratch: &mut [BodyAcceleration],
        out: &mut [f64],
    ) {
        assert_eq!(out.len(), self.rows(), "one term per row");
        tree.outward_accelerations(state, None, scratch);
        // A held basebody's rows are its velocities themselves.
        out[..self.held].fill(0.0);
        let mut row = self.held;
        for (cut, &n) in self.cuts.iter().zip(&self.cut_rows) {
            let acceleration = |a: &Attachment| match a.body {
                Some(i) => {
                    scratch[i].of_point(state.body(i), &(point(state, a) - state.body(i).origin))
                }
                None => Vector3::zeros(),
            };
            let relative = acceleration(&cut.b) - acceleration(&cut.a);
            let r = &mut out[row..row + n];
            match cut.kind {
                CutKind::Coincident => r.copy_from_slice(&relative.as_slice()[..n]),
                CutKind::Distance { length } => {
                    let e = point(state, &cut.b) - point(state, &cut.a);
                    let rate = point_velocity(state, &cut.b) - point_velocity(state, &cut.a);
                    r[0] = (rate.norm_squared() + e.dot(&relative)) / length;
                }
            }
            row += n;
        }
    }

    /// The rows of `Φ` named for messages: `"<held basebody> x"`,
    /// `"<cut> y"`, ... with `names[k]` the name of cut `k`.
    pub fn row_names(&self, basebody: &str, names: &[String]) -> Vec<String> {
        let axes = ["x", "y", "z", "roll", "pitch", "yaw"];
        let held_axes: &[&str] = match self.held {
            3 => &["x", "y", "theta"],
            _ => &axes,
        };
        let mut out: Vec<String> =
            held_axes.iter().take(self.held).map(|a| format!("{basebody} held: {a}")).collect();
        for ((cut, &n), name) in self.cuts.iter().zip(&self.cut_rows).zip(names) {
            match cut.kind {
                CutKind::Coincident => out.extend(axes[..n].iter().map(|a| format!("{name} {a}"))),
                CutKind::Distance { .. } => out.push(format!("{name} length")),
            }
        }
        out
    }

    /// Rows of a coincidence (2 planar, 3 spatial).
    pub fn point_rows(&self) -> usize {
        self.point_rows
    }
}

/// The global position of an attachment, after
/// [`KinematicTree::update_positions`].
pub fn point(state: &KinematicState, a: &Attachment) -> Vector3<f64> {
    match a.body {
        Some(i) => {
            let b = state.body(i);
            b.origin + b.rotation * a.point
        }
        None => a.point,
    }
}

/// The global velocity of an attachment, after [`KinematicTree::update`].
pub fn point_velocity(state: &KinematicState, a: &Attachment) -> Vector3<f64> {
    match a.body {
        Some(i) => state.body(i).point_velocity(&point(state, a)),
        None => Vector3::zeros(),
    }
}

/// Calls `f(c, ∂ṗ/∂v_c)` for every generalized velocity `c` that moves the
/// point `p` fixed on `body`: the basebody's and those of the joints on
/// the body's path to it.
fn each_column(
    tree: &KinematicTree,
    state: &KinematicState,
    body: usize,
    p: &Vector3<f64>,
    mut f: impl FnMut(usize, Vector3<f64>),
) {
    let base = tree.basebody();
    let b0 = state.body(0);
    for c in 0..base.nv() {
        let (linear, angular) = base.motion_column(&b0.rotation, c);
        f(c, linear + angular.cross(&(p - b0.origin)));
    }
    for j in tree.topology().path_to_basebody(body).filter(|&j| j != 0) {
        let bj = state.body(j);
        let column = match tree.joint(j).kind {
            JointKind::Revolute => bj.axis.cross(&(p - bj.origin)),
            JointKind::Translational => bj.axis,
        };
        f(tree.v_index(j), column);
    }
}
