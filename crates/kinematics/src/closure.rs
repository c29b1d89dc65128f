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

use nalgebra::{DMatrix, Matrix3, Vector3};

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

    /// The same cut with its directions on A and on B given in other axes
    /// (`on_a` and `on_b` turn them: rotations).
    pub fn turned(
        &self,
        on_a: impl Fn(&Vector3<f64>) -> Vector3<f64>,
        on_b: impl Fn(&Vector3<f64>) -> Vector3<f64>,
    ) -> Self {
        match self {
            Self::Revolute { normals, axis } => {
                Self::Revolute { normals: normals.map(|n| on_a(&n)), axis: on_b(axis) }
            }
            Self::Universal { axis_a, axis_b } => {
                Self::Universal { axis_a: on_a(axis_a), axis_b: on_b(axis_b) }
            }
            other => *other,
        }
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

/// One side of a cut at a state, global components: its point and the
/// motion of the body it is fixed on (the ground's at rest). Every
/// formulation reads its sides from its own coordinates; the rows
/// ([`CutConstraint::rows`]) are the same for all.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Side {
    /// The point.
    pub point: Vector3<f64>,
    /// Its velocity.
    pub velocity: Vector3<f64>,
    /// The body's orientation (its frame's or another fixed on it: the
    /// cut's directions are given in the same one).
    pub rotation: Matrix3<f64>,
    /// The body's angular velocity.
    pub angular: Vector3<f64>,
    /// The point's acceleration with the coordinates' second derivatives
    /// zero (the velocity products).
    pub acceleration: Vector3<f64>,
    /// The body's angular acceleration likewise.
    pub angular_acceleration: Vector3<f64>,
}

impl Side {
    /// A point of the ground.
    pub fn ground(point: Vector3<f64>) -> Self {
        let z = Vector3::zeros();
        Self {
            point,
            velocity: z,
            rotation: Matrix3::identity(),
            angular: z,
            acceleration: z,
            angular_acceleration: z,
        }
    }
}

/// What a cut row's rate is made of: `Φ̇_r = D · (ṗ_B, ω_B) − D · (ṗ_A,
/// ω_A)`, the same `D` on both sides. A formulation's Jacobian row on a
/// body's velocities is `D` through the map from them to the point's
/// velocity and the body's angular velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowDirection {
    /// On the point's velocity.
    pub linear: Vector3<f64>,
    /// On the body's angular velocity.
    pub angular: Vector3<f64>,
}

impl RowDirection {
    /// The row's rate `Φ̇_r` between sides `a` and `b`.
    pub fn rate(&self, a: &Side, b: &Side) -> f64 {
        self.linear.dot(&(b.velocity - a.velocity)) + self.angular.dot(&(b.angular - a.angular))
    }
}

/// The most rows one cut has (a revolute joint in 3-D).
pub const MAX_CUT_ROWS: usize = 5;

/// The rows of one cut at a state ([`CutConstraint::rows`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CutRows {
    /// The number of rows.
    pub len: usize,
    /// `Φ`.
    pub phi: [f64; MAX_CUT_ROWS],
    /// `D` of each row.
    pub direction: [RowDirection; MAX_CUT_ROWS],
    /// `Φ̈` with the coordinates' second derivatives zero: `D` on the
    /// sides' accelerations plus the terms of `D`'s own rate.
    pub bias: [f64; MAX_CUT_ROWS],
}

impl CutConstraint {
    /// The cut's rows between sides `a` and `b` (`point_rows` of a
    /// coincidence: 2 in the plane, 3 in space).
    ///
    /// A coincidence is `e = p_B − p_A`, `D = (e_k, 0)`. A distance is
    /// `(|e|² − L²) / (2L)`, `D = (e / L, 0)`, the bias `D · (a_B − a_A) +
    /// |ė|² / L`. A normal row is `(R_A d_A) · (R_B d_B)`, whose rate is
    /// `(ω_A − ω_B) · c` with `c = d_A × d_B` (global): `D = (0, −c)`, the
    /// bias `(α_A − α_B) · c + (ω_A − ω_B) · ċ`.
    pub fn rows(&self, point_rows: usize, a: &Side, b: &Side) -> CutRows {
        let zero = RowDirection { linear: Vector3::zeros(), angular: Vector3::zeros() };
        let mut out = CutRows {
            len: 0,
            phi: [0.0; MAX_CUT_ROWS],
            direction: [zero; MAX_CUT_ROWS],
            bias: [0.0; MAX_CUT_ROWS],
        };
        let e = b.point - a.point;
        let relative = b.acceleration - a.acceleration;
        if let CutKind::Distance { length } = self.kind {
            let rate = b.velocity - a.velocity;
            out.phi[0] = (e.norm_squared() - length * length) / (2.0 * length);
            out.direction[0].linear = e / length;
            out.bias[0] = (rate.norm_squared() + e.dot(&relative)) / length;
            out.len = 1;
            return out;
        }
        for k in 0..point_rows {
            out.phi[k] = e[k];
            out.direction[k].linear = Vector3::ith(k, 1.0);
            out.bias[k] = relative[k];
        }
        let (on_a, on_b) = self.kind.normals();
        let d_b = b.rotation * on_b;
        let w_b = b.angular.cross(&d_b);
        for (k, d) in on_a.iter().enumerate() {
            let r = point_rows + k;
            let d_a = a.rotation * d;
            let c = d_a.cross(&d_b);
            let c_rate = a.angular.cross(&d_a).cross(&d_b) + d_a.cross(&w_b);
            out.phi[r] = d_a.dot(&d_b);
            out.direction[r].angular = -c;
            out.bias[r] = (a.angular_acceleration - b.angular_acceleration).dot(&c)
                + (a.angular - b.angular).dot(&c_rate);
        }
        out.len = point_rows + on_a.len();
        out
    }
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
            let rows = cut.rows(self.point_rows, &side(state, &cut.a), &side(state, &cut.b));
            cuts[row..row + n].copy_from_slice(&rows.phi[..n]);
            row += n;
        }
    }

    /// `G = Φ_q` per unit of the generalized velocities into `out`
    /// ([`rows`](Self::rows) × [`KinematicTree::nv`]), after
    /// [`KinematicTree::update_positions`]: each row's `D`
    /// ([`CutConstraint::rows`]) on the columns of `T` (Eq. 23) of its
    /// points, `U_j × (p − r_j)` and `U_j` (revolute) or `U_j` and 0
    /// (translational) for joint `j` on a point's path.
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
            let (a, b) = (side(state, &cut.a), side(state, &cut.b));
            let rows = cut.rows(self.point_rows, &a, &b);
            for (attachment, p, sign) in [(&cut.b, b.point, 1.0), (&cut.a, a.point, -1.0)] {
                let Some(body) = attachment.body else { continue };
                each_column(tree, state, body, &p, |c, linear, angular| {
                    for (r, d) in rows.direction[..n].iter().enumerate() {
                        out[(row + r, c)] +=
                            sign * (d.linear.dot(&linear) + d.angular.dot(&angular));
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
        let accelerated = |a: &Attachment| {
            let mut s = side(state, a);
            if let Some(i) = a.body {
                s.acceleration =
                    scratch[i].of_point(state.body(i), &(s.point - state.body(i).origin));
                s.angular_acceleration = scratch[i].angular;
            }
            s
        };
        for (cut, &n) in self.cuts.iter().zip(&self.cut_rows) {
            let rows = cut.rows(self.point_rows, &accelerated(&cut.a), &accelerated(&cut.b));
            out[row..row + n].copy_from_slice(&rows.bias[..n]);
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

/// An attachment's side of a cut at a tree's state (after
/// [`KinematicTree::update_positions`] for its point and orientation,
/// [`KinematicTree::update`] for its motion), accelerations zero.
fn side(state: &KinematicState, a: &Attachment) -> Side {
    match a.body {
        Some(i) => {
            let b = state.body(i);
            let point = b.origin + b.rotation * a.point;
            Side {
                point,
                velocity: b.point_velocity(&point),
                rotation: b.rotation,
                angular: b.angular_velocity,
                ..Side::ground(point)
            }
        }
        None => Side::ground(a.point),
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
