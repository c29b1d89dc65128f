//! Kinematics and compliance (K&C) of a vehsim model's suspensions
//! (`shared/spec/hmmwv.md`, "Kinematics and compliance"; `docs/kinematics.md`).
//!
//! Each tire's corner is driven through wheel travel with the chassis held:
//! at each travel `z` (the wheel centre's rise along the chassis' Z from
//! the design pose) the corner's joint coordinates solve
//!
//! ```text
//! Φ(q) = 0,    z_w(q) − z_w(q₀) = z
//! ```
//!
//! by Newton's method (the loops' rows and the travel's, least change),
//! continued from the design pose outward, so a corner's loops are closed
//! at every point with no dynamics. At each point the tangent `dq/dz`
//! (the same system's derivative) gives the motion ratios exactly. The
//! quantities are the spec's: camber, toe, caster and kingpin inclination,
//! track and wheelbase change, each spring's and damper's motion ratio and
//! the kinematic roll-centre height; and with opposite travel on an axle,
//! roll camber and roll steer.
//!
//! The corner's bodies are found from the model: the wheel's side of the
//! tree below the lowest ancestor at which its loops close (the chassis of
//! a double wishbone, a quarter-car rig's sprung mass), and its linkage
//! from the model file's joints: two arms (a revolute to the chassis and a
//! ball joint on the wheel's body) make a double wishbone, one arm and a
//! cylindrical joint to a strut a MacPherson strut. A corner with neither
//! (a translational strut) has no kingpin and no roll centre, and its
//! camber and toe are constant: it is reported, not refused.
//!
//! ```
//! use vehsim_model::Model;
//! use vehsim_suspension::Kinematics;
//!
//! let model = Model::from_toml(vehsim_models::FULL_CAR_TOML, std::path::Path::new(".")).unwrap();
//! let kc = Kinematics::new(&model).unwrap();
//! let fl = kc.corner("fl").unwrap();
//! let curve = kc.travel(fl, &[-0.05, 0.0, 0.05]).unwrap();
//! // A translational strut: the wheel moves straight up, the spring shortens as it does.
//! assert!(curve.points.iter().all(|p| p.camber.abs() < 1e-12 && p.toe.abs() < 1e-12));
//! assert!((curve.points[2].motion_ratios[0] + 1.0).abs() < 1e-12);
//! ```

mod corner;

use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use serde::Serialize;
use vehsim_kinematics::KinematicState;
use vehsim_model::Model;

pub use corner::{Corner, Side};
use corner::{Element, Geometry};

/// What K&C analysis refuses, each a one-line message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// A planar model: camber, toe and track are out of its plane.
    #[error(
        "model '{model}' is planar: kinematics and compliance need a spatial model (camber, toe \
         and track change are out of the plane)"
    )]
    Planar {
        /// The model's name.
        model: String,
    },
    /// The model has no tires, so no corners.
    #[error("model '{model}' has no tires: a corner is a tire's wheel")]
    NoCorners {
        /// The model's name.
        model: String,
    },
    /// No corner of that name.
    #[error("no corner '{name}' in model '{model}' (its corners: {known})")]
    UnknownCorner {
        /// The name asked for.
        name: String,
        /// The model's name.
        model: String,
        /// The corners it has, comma-separated.
        known: String,
    },
    /// A corner that cannot be driven.
    #[error("corner '{corner}': {problem}")]
    Corner {
        /// Its name.
        corner: String,
        /// Why.
        problem: String,
    },
    /// The loops cannot be closed beyond a travel.
    #[error(
        "corner '{corner}' locks at a wheel travel of {reached:.4} m: its loops cannot be closed \
         beyond it (asked for {asked:.4} m)"
    )]
    Locks {
        /// The corner.
        corner: String,
        /// The last travel reached, m.
        reached: f64,
        /// The travel asked for, m.
        asked: f64,
    },
    /// `--roll` on a corner with no wheel opposite it.
    #[error(
        "corner '{corner}' has no opposite corner on its axle (a wheel at the same x on the other \
         side): roll needs one"
    )]
    NoOpposite {
        /// The corner.
        corner: String,
    },
    /// The design pose does not close the loops.
    #[error("model '{model}': {problem}")]
    Design {
        /// The model's name.
        model: String,
        /// Why.
        problem: String,
    },
}

/// The K&C quantities of one corner at one wheel travel. Angles in rad,
/// lengths in m (ISO 8855 axes of the chassis at its design pose).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TravelPoint {
    /// Wheel travel `z`: the wheel centre's rise from the design pose.
    pub travel: f64,
    /// `atan2(−s_z, hypot(s_x, s_y))` of the outboard spin axis `s`:
    /// positive with the top of the wheel outboard.
    pub camber: f64,
    /// `atan2(s_x, |s_y|)`: positive toe-in.
    pub toe: f64,
    /// `atan2(−k_x, k_z)` of the kingpin axis `k`: positive with its top
    /// rearward (`None` without arms).
    pub caster: Option<f64>,
    /// `atan2(∓k_y, k_z)` (− left, + right): positive with the top
    /// inboard.
    pub kingpin_inclination: Option<f64>,
    /// The wheel centre's outboard displacement.
    pub track_change: f64,
    /// The wheel centre's x displacement.
    pub wheelbase_change: f64,
    /// Each element's length (a joint element's: its joint variable), in
    /// the order of [`Corner::element_names`].
    pub lengths: Vec<f64>,
    /// Each element's `dl/dz` (negative when it shortens in bump).
    pub motion_ratios: Vec<f64>,
    /// The kinematic roll-centre height above the ground plane through
    /// the contact point (`None` without arms, or with parallel arms).
    pub roll_centre_height: Option<f64>,
    /// The joint positions at this travel (every coordinate of the model;
    /// the chassis and the other corners at the design pose).
    #[serde(skip)]
    pub q: Vec<f64>,
    /// `dq/dz` as generalized velocities (zero off the corner).
    #[serde(skip)]
    pub tangent: Vec<f64>,
}

/// A corner's K&C curve over wheel travel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TravelCurve {
    /// The corner's name.
    pub corner: String,
    /// Its side.
    pub side: Side,
    /// The names of its springs and dampers, as [`TravelPoint::lengths`].
    pub elements: Vec<String>,
    /// Whether it has arms (a kingpin and a roll centre).
    pub linkage: bool,
    /// One per travel asked for, in the order asked.
    pub points: Vec<TravelPoint>,
}

/// An axle at one roll angle of the chassis: opposite wheel travel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RollPoint {
    /// The chassis' roll relative to the ground, rad (ISO 8855: positive
    /// with the left side up, so the left wheel rebounds).
    pub roll: f64,
    /// The corner's travel and quantities.
    pub corner: TravelPoint,
    /// The opposite corner's.
    pub opposite: TravelPoint,
    /// The corner's camber relative to the ground, `camber − side·roll`.
    pub camber_to_ground: f64,
    /// The opposite corner's.
    pub opposite_camber_to_ground: f64,
}

/// An axle rolled through a range of angles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RollCurve {
    /// The corner and its opposite.
    pub corner: String,
    /// The opposite corner's name.
    pub opposite: String,
    /// The track between their wheel centres at the design pose, m.
    pub track: f64,
    /// `d camber / d roll` of the corner at zero roll, relative to the
    /// chassis (rad/rad).
    pub roll_camber: f64,
    /// `d toe / d roll` of the corner at zero roll (rad/rad).
    pub roll_steer: f64,
    /// One per roll angle asked for.
    pub points: Vec<RollPoint>,
}

/// The K&C analysis of a model: its corners at the design pose.
#[derive(Debug, Clone)]
pub struct Kinematics<'m> {
    model: &'m Model,
    /// Every position at the design pose.
    design_q: Vec<f64>,
    design: KinematicState,
    corners: Vec<Corner>,
}

/// Newton's iterations per travel point, at most.
const ITERATIONS: usize = 30;
/// The smallest travel step of the continuation before a corner is said
/// to lock, m.
const SMALLEST_STEP: f64 = 1e-7;
/// The travel equation's tolerance, m.
const TRAVEL_TOLERANCE: f64 = 1e-12;

impl<'m> Kinematics<'m> {
    /// The corners of `model` at its design pose (every joint coordinate
    /// zero; the loops' initial state when zero does not close them).
    ///
    /// # Errors
    /// [`KinematicsError::Planar`], [`KinematicsError::NoCorners`] without
    /// tires,
    /// [`KinematicsError::Design`] when neither pose closes the loops.
    pub fn new(model: &'m Model) -> Result<Self, KinematicsError> {
        if model.space() == vehsim_model::Space::Planar {
            return Err(KinematicsError::Planar { model: model.name().to_owned() });
        }
        if model.tires().is_empty() {
            return Err(KinematicsError::NoCorners { model: model.name().to_owned() });
        }
        let tree = model.tree();
        let mut q = tree.basebody().origin_coordinates().to_vec();
        q.resize(model.nq(), 0.0);
        let tolerance = model.loops().tolerance();
        let closes =
            |q: &[f64]| model.constraint_residual(q).iter().all(|r| r.abs() <= 10.0 * tolerance);
        if !closes(&q) {
            match model.loops().initial() {
                Some(initial) if closes(&initial.q) => q.clone_from(&initial.q),
                _ => {
                    return Err(KinematicsError::Design {
                        model: model.name().to_owned(),
                        problem: "the loops are not closed with every joint coordinate zero nor \
                                  at the file's [initial] state: no design pose to start from"
                            .into(),
                    });
                }
            }
        }
        let mut design = tree.new_state();
        tree.update(&mut design, &q, &vec![0.0; model.dof()]);
        let corners = corner::corners(model, &design)?;
        Ok(Self { model, design_q: q, design, corners })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        self.model
    }

    /// Every corner, in the order of the model's tires.
    pub fn corners(&self) -> &[Corner] {
        &self.corners
    }

    /// The corner called `name` (`fl`, or the tire's own name `tire_fl`).
    ///
    /// # Errors
    /// [`KinematicsError::UnknownCorner`] listing the corners there are.
    pub fn corner(&self, name: &str) -> Result<&Corner, KinematicsError> {
        self.corners.iter().find(|c| c.name == name || c.tire == name).ok_or_else(|| {
            KinematicsError::UnknownCorner {
                name: name.to_owned(),
                model: self.model.name().to_owned(),
                known: self.corners.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", "),
            }
        })
    }

    /// The corner on the other side of `corner`'s axle: its wheel centre
    /// at the same x (within 5 cm) and the mirrored y.
    ///
    /// # Errors
    /// [`KinematicsError::NoOpposite`].
    pub fn opposite(&self, corner: &Corner) -> Result<&Corner, KinematicsError> {
        let c = corner.wheel.position(&self.design);
        self.corners
            .iter()
            .filter(|o| o.side != corner.side)
            .find(|o| {
                let p = o.wheel.position(&self.design);
                (p.x - c.x).abs() < 0.05 && (p.y + c.y).abs() < 0.05
            })
            .ok_or_else(|| KinematicsError::NoOpposite { corner: corner.name.clone() })
    }

    /// `corner`'s quantities at each wheel travel of `travels` (m, any
    /// order), the chassis held at the design pose.
    ///
    /// # Errors
    /// [`KinematicsError::Locks`] where the loops cannot follow.
    pub fn travel(&self, corner: &Corner, travels: &[f64]) -> Result<TravelCurve, KinematicsError> {
        let mut solver = Solver::new(self, corner);
        // Continued from the design pose outward, each side in order.
        let mut order: Vec<usize> = (0..travels.len()).collect();
        order.sort_by(|&a, &b| travels[a].total_cmp(&travels[b]));
        let split = order.partition_point(|&k| travels[k] < 0.0);
        let mut points: Vec<Option<TravelPoint>> = vec![None; travels.len()];
        for side in [&order[split..], &order[..split]] {
            let mut q = self.design_q.clone();
            solver.tangent = solver.tangent_at(&q);
            let mut at = 0.0;
            let walk: Vec<usize> = if side.first().is_some_and(|&k| travels[k] < 0.0) {
                side.iter().rev().copied().collect()
            } else {
                side.to_vec()
            };
            for k in walk {
                solver.reach(&mut q, &mut at, travels[k])?;
                points[k] = Some(self.measure(corner, &mut solver, &q, travels[k]));
            }
        }
        Ok(TravelCurve {
            corner: corner.name.clone(),
            side: corner.side,
            elements: corner.element_names(),
            linkage: corner.has_linkage(),
            points: points.into_iter().map(|p| p.expect("every travel solved")).collect(),
        })
    }

    /// `corner`'s axle at each chassis roll angle of `rolls` (rad): the
    /// corner and its opposite travelling `∓ side (t/2) tan φ` (`t` the
    /// design track), with roll camber and roll steer at zero roll.
    ///
    /// # Errors
    /// [`KinematicsError::NoOpposite`], [`KinematicsError::Locks`].
    pub fn roll(&self, corner: &Corner, rolls: &[f64]) -> Result<RollCurve, KinematicsError> {
        let opposite = self.opposite(corner)?;
        let track =
            (corner.wheel.position(&self.design).y - opposite.wheel.position(&self.design).y).abs();
        let travel = |c: &Corner, phi: f64| -c.side.sign() * 0.5 * track * phi.tan();
        // Two small rolls for the derivatives at zero.
        const H: f64 = 1e-4;
        let mut all: Vec<f64> = rolls.to_vec();
        all.extend([-H, H]);
        let ours =
            self.travel(corner, &all.iter().map(|&p| travel(corner, p)).collect::<Vec<_>>())?;
        let theirs =
            self.travel(opposite, &all.iter().map(|&p| travel(opposite, p)).collect::<Vec<_>>())?;
        let n = rolls.len();
        let (minus, plus) = (&ours.points[n], &ours.points[n + 1]);
        let (roll_camber, roll_steer) =
            ((plus.camber - minus.camber) / (2.0 * H), (plus.toe - minus.toe) / (2.0 * H));
        let points = rolls
            .iter()
            .zip(ours.points.into_iter().zip(theirs.points))
            .map(|(&roll, (c, o))| RollPoint {
                roll,
                camber_to_ground: c.camber - corner.side.sign() * roll,
                opposite_camber_to_ground: o.camber - opposite.side.sign() * roll,
                corner: c,
                opposite: o,
            })
            .collect();
        Ok(RollCurve {
            corner: corner.name.clone(),
            opposite: opposite.name.clone(),
            track,
            roll_camber,
            roll_steer,
            points,
        })
    }

    /// The quantities at the solved positions `q`.
    fn measure(
        &self,
        corner: &Corner,
        solver: &mut Solver<'_, '_>,
        q: &[f64],
        travel: f64,
    ) -> TravelPoint {
        let tangent = solver.tangent.clone();
        let tree = self.model.tree();
        let state = &mut solver.state;
        tree.update(state, q, &tangent);
        let state = &*state;
        let wheel = corner.wheel.position(state);
        let start = corner.wheel.position(&self.design);
        let s = state.body(corner.wheel.body).rotation * corner.spin;
        let camber = (-s.z).atan2(s.x.hypot(s.y));
        let toe = s.x.atan2(s.y.abs());
        let side = corner.side.sign();
        let kingpin = match &corner.geometry {
            Geometry::Wishbones { lower, upper } => {
                Some(upper.ball.position(state) - lower.ball.position(state))
            }
            Geometry::Strut { arm, top, .. } => Some(top - arm.ball.position(state)),
            Geometry::Plain => None,
        };
        let (mut lengths, mut ratios) = (Vec::new(), Vec::new());
        for e in &corner.elements {
            let (l, rate) = match e {
                Element::Points { a, b, .. } => {
                    let d = b.position(state) - a.position(state);
                    let l = d.norm();
                    (l, d.dot(&(b.velocity(state) - a.velocity(state))) / l)
                }
                Element::Joint { velocity, .. } => {
                    let offset = self.model.nq() - self.model.dof();
                    (q[velocity + offset], tangent[*velocity])
                }
            };
            lengths.push(l);
            ratios.push(rate);
        }
        TravelPoint {
            travel,
            camber,
            toe,
            caster: kingpin.map(|k| (-k.x).atan2(k.z)),
            kingpin_inclination: kingpin.map(|k| (-side * k.y).atan2(k.z)),
            track_change: side * (wheel.y - start.y),
            wheelbase_change: wheel.x - start.x,
            lengths,
            motion_ratios: ratios,
            roll_centre_height: roll_centre(corner, state, &wheel, &s),
            q: q.to_vec(),
            tangent,
        }
    }
}

/// The kinematic roll-centre height (`shared/spec/hmmwv.md`): the
/// front-view instant centre of the wheel's body from its arms (or arm and
/// strut) in the transverse plane through the wheel centre, the line from
/// the contact point through it, where it crosses `y = 0`.
fn roll_centre(
    corner: &Corner,
    state: &KinematicState,
    wheel: &Vector3<f64>,
    spin: &Vector3<f64>,
) -> Option<f64> {
    // Lines in the (y, z) plane as n · p = c.
    let arm_line = |arm: &corner::Arm| {
        let ball = arm.ball.position(state);
        let n = arm.axis.cross(&(ball - arm.pivot));
        let c = n.dot(&arm.pivot) - n.x * wheel.x;
        (Vector2::new(n.y, n.z), c)
    };
    let (first, second) = match &corner.geometry {
        Geometry::Wishbones { lower, upper } => (arm_line(lower), arm_line(upper)),
        Geometry::Strut { arm, top, strut, axis } => {
            let w = state.body(*strut).rotation * axis;
            let n = Vector2::new(w.y, w.z);
            (arm_line(arm), (n, n.dot(&Vector2::new(top.y, top.z))))
        }
        Geometry::Plain => return None,
    };
    let m = nalgebra::Matrix2::from_rows(&[first.0.transpose(), second.0.transpose()]);
    let centre = m.try_inverse()? * Vector2::new(first.1, second.1);
    // The contact point: the lowest point of the wheel's circle.
    let up = Vector3::z() - spin * spin.z;
    let contact = wheel - up.normalize() * corner.radius;
    let (cy, cz) = (contact.y, contact.z);
    let dy = centre.x - cy;
    if dy.abs() < 1e-12 {
        return None;
    }
    let t = -cy / dy;
    Some(t * (centre.y - cz))
}

/// Newton's method on a corner's loops and its travel.
struct Solver<'k, 'm> {
    kc: &'k Kinematics<'m>,
    corner: &'k Corner,
    state: KinematicState,
    /// The corner's velocity columns' position indices.
    positions: Vec<usize>,
    velocity: Vec<f64>,
    /// The wheel centre's height at the design pose.
    start: f64,
    /// `dq/dz` at the last point reached.
    tangent: Vec<f64>,
}

impl<'k, 'm> Solver<'k, 'm> {
    fn new(kc: &'k Kinematics<'m>, corner: &'k Corner) -> Self {
        let model = kc.model;
        let offset = model.nq() - model.dof();
        Self {
            kc,
            corner,
            state: model.tree().new_state(),
            positions: corner.velocities.iter().map(|v| v + offset).collect(),
            velocity: vec![0.0; model.dof()],
            start: corner.wheel.position(&kc.design).z,
            tangent: vec![0.0; model.dof()],
        }
    }

    /// The residual `[Φ; z − target]` and its Jacobian in the corner's
    /// columns at `q`.
    fn system(&mut self, q: &[f64], target: f64) -> (DVector<f64>, DMatrix<f64>) {
        let model = self.kc.model;
        let tree = model.tree();
        let phi = model.constraint_residual(q);
        let g = model.constraint_jacobian(q);
        let (m, k) = (phi.len(), self.corner.velocities.len());
        let mut r = DVector::zeros(m + 1);
        let mut j = DMatrix::zeros(m + 1, k);
        r.rows_mut(0, m).copy_from_slice(&phi);
        tree.update_positions(&mut self.state, q);
        r[m] = self.corner.wheel.position(&self.state).z - self.start - target;
        for (c, &v) in self.corner.velocities.iter().enumerate() {
            j.view_mut((0, c), (m, 1)).copy_from(&g.column(v));
            self.velocity[v] = 1.0;
            tree.update_velocities(&mut self.state, &self.velocity);
            self.velocity[v] = 0.0;
            j[(m, c)] = self.corner.wheel.velocity(&self.state).z;
        }
        (r, j)
    }

    /// Newton from `q` to the travel `target`: the tangent there when it
    /// converges, `None` when it does not or the Jacobian is singular.
    fn solve(&mut self, q: &mut [f64], target: f64) -> Option<Vec<f64>> {
        let tolerance = self.kc.model.loops().tolerance();
        for _ in 0..ITERATIONS {
            let (r, j) = self.system(q, target);
            let m = r.len() - 1;
            let converged = r.rows(0, m).amax() <= tolerance && r[m].abs() <= TRAVEL_TOLERANCE;
            let svd = j.svd(true, true);
            let (largest, smallest) = (svd.singular_values.max(), svd.singular_values.min());
            if smallest.is_nan() || smallest <= 1e-9 * largest {
                return None;
            }
            if converged {
                // The same factorization gives `dq/dz` there.
                return Some(self.tangent_of(&svd, largest));
            }
            let dx = svd.solve(&(-r), 1e-14 * largest).ok()?;
            // Steps of more than 0.2 (rad or m) leave Newton's basin.
            let scale = (0.2 / dx.amax()).min(1.0);
            for (&p, d) in self.positions.iter().zip(dx.iter()) {
                q[p] += scale * d;
            }
        }
        None
    }

    /// From `q` at travel `*at` to `target`, in smaller steps where Newton
    /// does not follow, each started from the tangent's prediction.
    fn reach(
        &mut self,
        q: &mut Vec<f64>,
        at: &mut f64,
        target: f64,
    ) -> Result<(), KinematicsError> {
        let mut step = target - *at;
        while (*at - target).abs() > 0.0 {
            let next = if (target - *at).abs() <= step.abs() { target } else { *at + step };
            let mut trial = q.clone();
            for (&p, &v) in self.positions.iter().zip(&self.corner.velocities) {
                trial[p] += self.tangent[v] * (next - *at);
            }
            if let Some(tangent) = self.solve(&mut trial, next) {
                *q = trial;
                *at = next;
                self.tangent = tangent;
                step *= 2.0;
            } else {
                step *= 0.5;
                if step.abs() < SMALLEST_STEP {
                    return Err(KinematicsError::Locks {
                        corner: self.corner.name.clone(),
                        reached: *at,
                        asked: target,
                    });
                }
            }
        }
        Ok(())
    }

    /// `dq/dz` at `q` as generalized velocities: `[G; ∇z] t = [0; 1]`.
    fn tangent_at(&mut self, q: &[f64]) -> Vec<f64> {
        let (_, j) = self.system(q, 0.0);
        let svd = j.svd(true, true);
        let largest = svd.singular_values.max();
        self.tangent_of(&svd, largest)
    }

    /// `t` of `[G; ∇z] t = [0; 1]` from the system's SVD.
    fn tangent_of(
        &self,
        svd: &nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>,
        largest: f64,
    ) -> Vec<f64> {
        let rows = svd.u.as_ref().map_or(0, |u| u.nrows());
        let mut rhs = DVector::zeros(rows);
        rhs[rows - 1] = 1.0;
        let mut out = vec![0.0; self.kc.model.dof()];
        if let Ok(t) = svd.solve(&rhs, 1e-14 * largest) {
            for (&v, x) in self.corner.velocities.iter().zip(t.iter()) {
                out[v] = *x;
            }
        }
        out
    }
}
