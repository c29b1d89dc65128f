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
    /// A revolute joint in 3-D: the points coincide and B's axis stays
    /// normal to two directions fixed on A (normal to A's axis), five
    /// rows: `e = 0`, `(R_A n_k) · (R_B a_B) = 0`.
    Revolute {
        /// Two unit directions on A normal to its axis (A's frame).
        normals: [Vector3<f64>; 2],
        /// B's axis (B's frame).
        axis: Vector3<f64>,
    },
    /// A universal joint: the points coincide and B's axis stays normal
    /// to A's, four rows: `e = 0`, `(R_A a_A) · (R_B a_B) = 0`.
    Universal {
        /// A's axis (A's frame).
        axis_a: Vector3<f64>,
        /// B's axis (B's frame), normal to A's.
        axis_b: Vector3<f64>,
    },
}

impl CutKind {
    /// A revolute cut whose axis is `axis_a` on A (A's frame) and `axis_b`
    /// on B (B's frame), the two the same line when the joint is closed.
    pub fn revolute(axis_a: &Vector3<f64>, axis_b: &Vector3<f64>) -> Self {
        let a = axis_a.normalize();
        // The coordinate axis least along `a`, made normal to it.
        let k = a.iamin();
        let first = (Vector3::ith(k, 1.0) - a * a[k]).normalize();
        Self::Revolute { normals: [first, a.cross(&first)], axis: axis_b.normalize() }
    }

    /// The directions on A that must stay normal to the direction on B,
    /// and that direction: none for a coincidence or a distance.
    fn normals(&self) -> (&[Vector3<f64>], Vector3<f64>) {
        match self {
            Self::Revolute { normals, axis } => (normals, *axis),
            Self::Universal { axis_a, axis_b } => (std::slice::from_ref(axis_a), *axis_b),
            Self::Coincident | Self::Distance { .. } => (&[], Vector3::zeros()),
        }
    }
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
        CutKind::Distance { .. } => 1,
        _ => point_rows + kind.normals().0.len(),
    }
}

impl Closure {
    /// The closure of `tree` by `cuts`, with the basebody held to the ground
    /// when `hold_basebody`; `planar` for a model in the X-Y plane (a
    /// coincidence is then two rows).
    ///
    /// # Panics
    /// If a planar closure is given a revolute or universal cut (in the
    /// plane a revolute cut is [`CutKind::Coincident`]).
    pub fn new(
        tree: &KinematicTree,
        cuts: Vec<CutConstraint>,
        hold_basebody: bool,
        planar: bool,
    ) -> Self {
        let point_rows = if planar { 2 } else { 3 };
        assert!(
            !planar || cuts.iter().all(|c| c.kind.normals().0.is_empty()),
            "a planar cut is a coincidence or a distance"
        );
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
                CutKind::Distance { length } => {
                    r[0] = (e.norm_squared() - length * length) / (2.0 * length);
                }
                _ => {
                    let (r, normal) = r.split_at_mut(self.point_rows);
                    r.copy_from_slice(&e.as_slice()[..self.point_rows]);
                    let (on_a, on_b) = cut.kind.normals();
                    let d_b = direction(state, cut.b.body, &on_b);
                    for (x, d) in normal.iter_mut().zip(on_a) {
                        *x = direction(state, cut.a.body, d).dot(&d_b);
                    }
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
            let along = match cut.kind {
                CutKind::Distance { length } => Some(e / length),
                _ => None,
            };
            // Each normal row's rate is `(ω_A − ω_B) · (d_A × d_B)`.
            let (on_a, on_b) = cut.kind.normals();
            let d_b = direction(state, cut.b.body, &on_b);
            let mut turns = [Vector3::zeros(); 2];
            for (t, d) in turns.iter_mut().zip(on_a) {
                *t = direction(state, cut.a.body, d).cross(&d_b);
            }
            let turns = &turns[..on_a.len()];
            for (attachment, sign) in [(&cut.b, 1.0), (&cut.a, -1.0)] {
                let Some(body) = attachment.body else { continue };
                let p = point(state, attachment);
                each_column(tree, state, body, &p, |c, velocity, angular| match along {
                    Some(d) => out[(row, c)] += sign * d.dot(&velocity),
                    None => {
                        for (r, x) in velocity.iter().take(self.point_rows).enumerate() {
                            out[(row + r, c)] += sign * x;
                        }
                        for (r, t) in turns.iter().enumerate() {
                            out[(row + self.point_rows + r, c)] -= sign * angular.dot(t);
                        }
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
                CutKind::Distance { length } => {
                    let e = point(state, &cut.b) - point(state, &cut.a);
                    let rate = point_velocity(state, &cut.b) - point_velocity(state, &cut.a);
                    r[0] = (rate.norm_squared() + e.dot(&relative)) / length;
                }
                _ => {
                    let (r, normal) = r.split_at_mut(self.point_rows);
                    r.copy_from_slice(&relative.as_slice()[..self.point_rows]);
                    // `d/dt [(ω_A − ω_B) · (d_A × d_B)]` with `v̇ = 0`.
                    let spin = |a: &Attachment| match a.body {
                        Some(i) => (state.body(i).angular_velocity, scratch[i].angular),
                        None => (Vector3::zeros(), Vector3::zeros()),
                    };
                    let ((w_a, dw_a), (w_b, dw_b)) = (spin(&cut.a), spin(&cut.b));
                    let (on_a, on_b) = cut.kind.normals();
                    let d_b = direction(state, cut.b.body, &on_b);
                    for (x, d) in normal.iter_mut().zip(on_a) {
                        let d_a = direction(state, cut.a.body, d);
                        let turn_rate = w_a.cross(&d_a).cross(&d_b) + d_a.cross(&w_b.cross(&d_b));
                        *x = (dw_a - dw_b).dot(&d_a.cross(&d_b)) + (w_a - w_b).dot(&turn_rate);
                    }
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
        for (cut, name) in self.cuts.iter().zip(names) {
            match cut.kind {
                CutKind::Distance { .. } => out.push(format!("{name} length")),
                _ => {
                    let p = self.point_rows;
                    out.extend(axes[..p].iter().map(|a| format!("{name} {a}")));
                    let normals = cut.kind.normals().0.len();
                    out.extend((1..=normals).map(|k| format!("{name} axis {k}")));
                }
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

/// A direction fixed on a body (its frame's components), or on the ground,
/// in global components, after [`KinematicTree::update_positions`].
fn direction(state: &KinematicState, body: Option<usize>, d: &Vector3<f64>) -> Vector3<f64> {
    match body {
        Some(i) => state.body(i).rotation * d,
        None => *d,
    }
}

/// The global velocity of an attachment, after [`KinematicTree::update`].
pub fn point_velocity(state: &KinematicState, a: &Attachment) -> Vector3<f64> {
    match a.body {
        Some(i) => state.body(i).point_velocity(&point(state, a)),
        None => Vector3::zeros(),
    }
}

/// Calls `f(c, ∂ṗ/∂v_c, ∂ω/∂v_c)` for every generalized velocity `c` that
/// moves the point `p` fixed on `body`: the basebody's and those of the
/// joints on the body's path to it.
fn each_column(
    tree: &KinematicTree,
    state: &KinematicState,
    body: usize,
    p: &Vector3<f64>,
    mut f: impl FnMut(usize, Vector3<f64>, Vector3<f64>),
) {
    let base = tree.basebody();
    let b0 = state.body(0);
    for c in 0..base.nv() {
        let (linear, angular) = base.motion_column(&b0.rotation, c);
        f(c, linear + angular.cross(&(p - b0.origin)), angular);
    }
    for j in tree.topology().path_to_basebody(body).filter(|&j| j != 0) {
        let bj = state.body(j);
        let (linear, angular) = match tree.joint(j).kind {
            JointKind::Revolute => (bj.axis.cross(&(p - bj.origin)), bj.axis),
            JointKind::Translational => (bj.axis, Vector3::zeros()),
        };
        f(tree.v_index(j), linear, angular);
    }
}
