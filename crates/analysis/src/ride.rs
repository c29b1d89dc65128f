//! Ride comfort and vehicle metrics of a run (`shared/spec/ride.md`),
//! computed row by row as the run goes: the ISO 2631-1 weighted
//! accelerations of a chassis point, each tire's dynamic load and
//! lift-off, each joint's travel. [`Ride`] knows nothing of how the rows
//! are made (any formulation, any driver); its memory is bounded by the
//! 1 s running window and the spectra's segments, whatever the run's
//! length.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use vehsim_forces::RoadProfile;
use vehsim_kinematics::planar::{PlanarBody, PlanarTree};
use vehsim_kinematics::{KinematicState, euler};
use vehsim_model::{AppliedForces, EquilibriumOptions, Model, PlanarBodies, Space};
use vehsim_signal::{
    Metrics, MetricsAccumulator, SignalError, Spectrum, StreamingWelch, Weighting, WeightingFilter,
};

use crate::AnalysisError;

/// The evaluation window's default start *(pinned)*, s.
pub const SETTLE: f64 = 2.0;

/// An axis of the chassis point's motion and its weighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Axis {
    /// Longitudinal (Wd).
    X,
    /// Lateral (Wd; spatial models).
    Y,
    /// Vertical (Wk).
    Z,
    /// Roll (We; spatial models).
    Roll,
    /// Pitch (We).
    Pitch,
    /// Yaw (We; spatial models).
    Yaw,
}

impl Axis {
    /// The axes a model has: planar X, Z, pitch; spatial all six.
    pub fn of(space: Space) -> &'static [Axis] {
        match space {
            Space::Planar => &[Axis::X, Axis::Z, Axis::Pitch],
            Space::Spatial => &[Axis::X, Axis::Y, Axis::Z, Axis::Roll, Axis::Pitch, Axis::Yaw],
        }
    }

    /// The axis's ISO 2631-1 weighting.
    pub const fn weighting(self) -> Weighting {
        match self {
            Self::X | Self::Y => Weighting::Wd,
            Self::Z => Weighting::Wk,
            Self::Roll | Self::Pitch | Self::Yaw => Weighting::We,
        }
    }

    /// Its name in outputs.
    pub const fn name(self) -> &'static str {
        match self {
            Self::X => "x",
            Self::Y => "y",
            Self::Z => "z",
            Self::Roll => "roll",
            Self::Pitch => "pitch",
            Self::Yaw => "yaw",
        }
    }

    /// The unit of its acceleration.
    pub const fn unit(self) -> &'static str {
        match self {
            Self::X | Self::Y | Self::Z => "m/s²",
            _ => "rad/s²",
        }
    }
}

/// The settings of a ride analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RideOptions {
    /// The chassis point whose acceleration is weighed, from the chassis'
    /// mass centre in its frame (its mass centre by default).
    pub point: Vector3<f64>,
    /// The evaluation window's start, s ([`SETTLE`]).
    pub settle: f64,
    /// Keep the spectra of the accelerations (for the plots).
    pub spectra: bool,
}

impl Default for RideOptions {
    fn default() -> Self {
        Self { point: Vector3::zeros(), settle: SETTLE, spectra: false }
    }
}

/// One axis's metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisReport {
    /// The axis.
    pub axis: Axis,
    /// The weighted metrics.
    pub metrics: Metrics,
    /// The unweighted and weighted acceleration spectra (when asked for).
    pub spectra: Option<(Spectrum, Spectrum)>,
}

/// One tire's loads over the window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TireReport {
    /// The tire.
    pub name: String,
    /// Its static load `F_static`, N: the vehicle at rest on flat ground.
    pub static_load: f64,
    /// `std(F) / F_static`.
    pub dynamic_load_coefficient: f64,
    /// The fraction of the window the tire carries no load.
    pub lift_off_fraction: f64,
}

/// One joint's travel over the window, about its static value (the
/// vehicle at rest on flat ground).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointReport {
    /// The joint variable's name.
    pub name: String,
    /// R.m.s. of the travel about the static value.
    pub travel_rms: f64,
    /// The smallest travel (the joint variable minus its static value).
    pub travel_min: f64,
    /// The largest travel.
    pub travel_max: f64,
    /// Seconds past the knee of the joint's spring (0 without a knee).
    pub time_past_knee: f64,
}

/// A ride's metrics: what [`Ride::finish`] gives.
#[derive(Debug, Clone, PartialEq)]
pub struct RideMetrics {
    /// The settings.
    pub options: RideOptions,
    /// The run's step, s (the signals' sample step).
    pub step: f64,
    /// The last sample's time, s.
    pub end: f64,
    /// Each axis's metrics.
    pub axes: Vec<AxisReport>,
    /// `sqrt(a_wx² + a_wy² + a_wz²)` (spatial models).
    pub total: Option<f64>,
    /// Each tire's loads.
    pub tires: Vec<TireReport>,
    /// Each joint's travel.
    pub joints: Vec<JointReport>,
    /// The chassis point's vertical acceleration (unweighted, Wk-weighted)
    /// as `(t, unweighted, weighted)` over the first [`HISTORY`] seconds of
    /// the evaluation window, every sample (for the plot).
    pub history: Vec<(f64, f64, f64)>,
}

/// The span of the time history kept for its plot, s.
pub const HISTORY: f64 = 10.0;

/// Running sums over the window of one quantity.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    count: usize,
    sum: f64,
    sum_squares: f64,
    min: f64,
    max: f64,
    flagged: usize,
}

impl Moments {
    fn push(&mut self, x: f64, flag: bool) {
        if self.count == 0 {
            (self.min, self.max) = (x, x);
        }
        self.count += 1;
        self.sum += x;
        self.sum_squares += x * x;
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        self.flagged += usize::from(flag);
    }

    fn variance(&self) -> f64 {
        let n = self.count.max(1) as f64;
        let mean = self.sum / n;
        (self.sum_squares / n - mean * mean).max(0.0)
    }
}

/// The applied forces at a row's state: the tire loads, the springs' and
/// dampers' forces of the row's positions and velocities. A row is `t`,
/// the position columns, the velocities, ... in the model's order (see
/// [`Ride`]). A planar model's bodies are placed by the planar recursions
/// (the recursive formula's), a spatial one's by the 3-D ones.
pub struct RowForces<'a> {
    model: &'a Model,
    blocks: (usize, usize),
    bodies: Bodies,
    applied: AppliedForces,
    q: Vec<f64>,
}

/// The kinematic state [`RowForces`] keeps.
enum Bodies {
    Planar { tree: PlanarTree, state: Vec<PlanarBody>, reference: Vec<Matrix3<f64>> },
    Spatial(KinematicState),
}

impl<'a> RowForces<'a> {
    /// Workspace for `model`'s rows.
    pub fn new(model: &'a Model) -> Self {
        let tree = model.tree();
        let bodies = match PlanarTree::new(tree) {
            Some(planar) => Bodies::Planar {
                state: vec![PlanarBody::default(); planar.len()],
                tree: planar,
                reference: tree.reference_frames().iter().map(|f| f.rotation).collect(),
            },
            None => Bodies::Spatial(tree.new_state()),
        };
        Self {
            model,
            blocks: (model.names().position_columns().len(), model.dof()),
            bodies,
            applied: model.new_applied_forces(),
            q: vec![0.0; model.nq()],
        }
    }

    /// The forces at `row`'s state.
    ///
    /// # Panics
    /// If the row is shorter than the model's positions and velocities.
    pub fn at(&mut self, row: &[f64]) -> &AppliedForces {
        let (np, nv) = self.blocks;
        self.model.names().read_positions(&row[1..1 + np], &mut self.q);
        let v = &row[1 + np..1 + np + nv];
        let tree = self.model.tree();
        let (nqb, nvb) = (tree.basebody().nq(), tree.basebody().nv());
        let (q, qj, vj) = (&self.q, &self.q[nqb..], &v[nvb..]);
        match &mut self.bodies {
            Bodies::Planar { tree, state, reference } => {
                tree.update(state, q, v);
                let motions = PlanarBodies { state, reference };
                self.model.applied_forces(&motions, qj, vj, &mut self.applied);
            }
            Bodies::Spatial(state) => {
                tree.update(state, q, v);
                self.model.applied_forces(state, qj, vj, &mut self.applied);
            }
        }
        &self.applied
    }

    /// The generalized positions of the last row given to [`at`](Self::at).
    pub fn q(&self) -> &[f64] {
        &self.q
    }
}

/// A ride's metrics, built row by row.
///
/// Each row is `t`, the position columns
/// ([`Coordinates::position_columns`](vehsim_model::Coordinates::position_columns):
/// a spatial chassis' roll, pitch and yaw among them), the velocities and
/// the accelerations, in the model's order (what `vehsim simulate` writes;
/// anything after the accelerations is ignored). Rows before the
/// evaluation window only run the filters.
pub struct Ride<'a> {
    model: &'a Model,
    options: RideOptions,
    step: f64,
    axes: Vec<(Axis, WeightingFilter, MetricsAccumulator)>,
    spectra: Vec<(StreamingWelch, StreamingWelch)>,
    blocks: (usize, usize),
    forces: RowForces<'a>,
    /// The generalized positions of the last row in the window.
    q: Vec<f64>,
    tires: Vec<Moments>,
    joints: Vec<Moments>,
    statics: Vec<f64>,
    static_loads: Vec<f64>,
    rows: usize,
    history: Vec<(f64, f64, f64)>,
    last: f64,
}

impl<'a> Ride<'a> {
    /// The chassis point's accelerations (chassis axes, no gravity) on
    /// each axis, from one row.
    fn accelerations(&self, row: &[f64], out: &mut [f64; 6]) {
        let (np, nv) = self.blocks;
        let (q, v, a) = (&row[1..1 + np], &row[1 + np..1 + np + nv], &row[1 + np + nv..]);
        let p = self.options.point;
        match self.model.space() {
            Space::Planar => {
                // Chassis axes: X forward, Y up, turned by θ.
                let (s, c) = q[2].sin_cos();
                let (w, alpha) = (v[2], a[2]);
                let ax = c * a[0] + s * a[1] - alpha * p.y - w * w * p.x;
                let ay = -s * a[0] + c * a[1] + alpha * p.x - w * w * p.y;
                *out = [ax, 0.0, ay, 0.0, alpha, 0.0];
            }
            Space::Spatial => {
                let rotation: Matrix3<f64> = euler::rotation(&q[3..7]);
                let linear = rotation.tr_mul(&Vector3::new(a[0], a[1], a[2]));
                let (w, alpha) = (Vector3::new(v[3], v[4], v[5]), Vector3::new(a[3], a[4], a[5]));
                let at = linear + alpha.cross(&p) + w.cross(&w.cross(&p));
                *out = [at.x, at.y, at.z, alpha.x, alpha.y, alpha.z];
            }
        }
    }

    /// A ride of `model` sampled every `step` up to `end_time`, weighed as
    /// `options` says.
    ///
    /// # Errors
    /// [`AnalysisError::Signal`] when the evaluation window holds no full
    /// second; [`AnalysisError::Equilibrium`] when the vehicle's static
    /// equilibrium on flat ground (its static loads and joint values) is
    /// not found.
    pub fn new(
        model: &'a Model,
        step: f64,
        end_time: f64,
        options: RideOptions,
    ) -> Result<Self, AnalysisError> {
        if options.settle + 1.0 > end_time + 1e-9 {
            return Err(
                SignalError::WindowTooShort { settle: options.settle, end: end_time }.into()
            );
        }
        let axes: Vec<(Axis, WeightingFilter, MetricsAccumulator)> = Axis::of(model.space())
            .iter()
            .map(|a| {
                (*a, a.weighting().filter(step), MetricsAccumulator::new(step, options.settle))
            })
            .collect();
        // Segments of a power of two samples (a radix-2 transform) near 8 s
        // (0.12 Hz resolution), at least 8 half-overlapping ones in the window.
        let window = ((end_time - options.settle) / step) as usize;
        let mut segment = ((8.0 / step) as usize).next_power_of_two();
        while segment > 16 && segment > 2 * window / 9 {
            segment /= 2;
        }
        let welch = || StreamingWelch::new(1.0 / step, segment);
        let spectra = if options.spectra {
            (0..axes.len()).map(|_| (welch(), welch())).collect()
        } else {
            Vec::new()
        };
        // The static loads and joint values are the vehicle's own, on flat
        // ground: where a random road starts is no part of them.
        let flat = model
            .on_flat_road()
            .static_equilibrium(model.run().start_x, &EquilibriumOptions::default())?;
        let nqb = model.tree().basebody().nq();
        let joints = model.dof() - model.tree().basebody().nv();
        let rows = (end_time / step).round() as usize + 1;
        Ok(Self {
            model,
            options,
            step,
            axes,
            spectra,
            blocks: (model.names().position_columns().len(), model.dof()),
            forces: RowForces::new(model),
            q: vec![0.0; model.nq()],
            tires: vec![Moments::default(); model.tires().len()],
            joints: vec![Moments::default(); joints],
            statics: flat.q[nqb..].to_vec(),
            static_loads: flat.tire_forces,
            rows: 0,
            history: Vec::with_capacity(((HISTORY / step) as usize + 1).min(rows)),
            last: 0.0,
        })
    }

    /// The metrics of the rows taken.
    ///
    /// # Errors
    /// [`AnalysisError::Signal`] when the rows did not reach a full second
    /// past the settling time, or a signal was not finite.
    pub fn finish(&self) -> Result<RideMetrics, AnalysisError> {
        let model = self.model;
        let mut reports = Vec::with_capacity(self.axes.len());
        for (k, (axis, _, metrics)) in self.axes.iter().enumerate() {
            let spectra = self.spectra.get(k).and_then(|(p, w)| Some((p.finish()?, w.finish()?)));
            reports.push(AxisReport { axis: *axis, metrics: metrics.finish()?, spectra });
        }
        let total = (model.space() == Space::Spatial).then(|| {
            reports
                .iter()
                .filter(|r| matches!(r.axis, Axis::X | Axis::Y | Axis::Z))
                .map(|r| r.metrics.a_w * r.metrics.a_w)
                .sum::<f64>()
                .sqrt()
        });
        let tires = model
            .tires()
            .iter()
            .zip(&self.tires)
            .zip(&self.static_loads)
            .map(|((tire, m), f0)| TireReport {
                name: tire.name.clone(),
                static_load: *f0,
                dynamic_load_coefficient: m.variance().sqrt() / f0,
                lift_off_fraction: m.flagged as f64 / m.count.max(1) as f64,
            })
            .collect();
        let nqb = model.tree().basebody().nq();
        let joints = model.coordinates()[nqb..]
            .iter()
            .zip(&self.joints)
            .map(|(name, m)| JointReport {
                name: name.clone(),
                travel_rms: (m.sum_squares / m.count.max(1) as f64).sqrt(),
                travel_min: m.min,
                travel_max: m.max,
                time_past_knee: m.flagged as f64 * self.step,
            })
            .collect();
        Ok(RideMetrics {
            options: self.options,
            step: self.step,
            end: self.last,
            axes: reports,
            total,
            tires,
            joints,
            history: self.history.clone(),
        })
    }

    /// Takes one row (see [`Ride`]), its tire loads computed from the
    /// row's state ([`RowForces`]).
    ///
    /// # Panics
    /// If the row is shorter than the model's columns.
    pub fn push(&mut self, row: &[f64]) {
        self.take(row, None);
    }

    /// Takes one row with the applied forces at its state, as the
    /// formulation that made the row computed them
    /// (`Formulation::forces`, handed over by the driver's
    /// `RowSink::row_with_forces`): nothing recomputed.
    ///
    /// # Panics
    /// If the row is shorter than the model's columns, or the forces are
    /// not the model's.
    pub fn push_with_forces(&mut self, row: &[f64], forces: &AppliedForces) {
        self.take(row, Some(forces));
    }

    fn take(&mut self, row: &[f64], forces: Option<&AppliedForces>) {
        let t = row[0];
        let mut acc = [0.0; 6];
        self.accelerations(row, &mut acc);
        let index = |axis: Axis| match axis {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
            Axis::Roll => 3,
            Axis::Pitch => 4,
            Axis::Yaw => 5,
        };
        let in_window = t >= self.options.settle - 1e-3 * self.step;
        let mut vertical = (0.0, 0.0);
        for (k, (axis, filter, metrics)) in self.axes.iter_mut().enumerate() {
            let raw = acc[index(*axis)];
            let weighted = filter.apply(raw);
            metrics.push(t, weighted);
            if let Some((plain, wtd)) = self.spectra.get_mut(k).filter(|_| in_window) {
                plain.push(raw);
                wtd.push(weighted);
            }
            if *axis == Axis::Z {
                vertical = (raw, weighted);
            }
        }
        if in_window && t <= self.options.settle + HISTORY + 1e-3 * self.step {
            self.history.push((t, vertical.0, vertical.1));
        }
        // Tire loads and joint travel at the row's state.
        if in_window {
            let applied = match forces {
                Some(forces) => forces,
                None => self.forces.at(row),
            };
            for (m, f) in self.tires.iter_mut().zip(&applied.tires) {
                m.push(*f, *f <= 0.0);
            }
            let springs = self.model.springs();
            let np = self.blocks.0;
            self.model.names().read_positions(&row[1..1 + np], &mut self.q);
            let nqb = self.model.tree().basebody().nq();
            for (k, m) in self.joints.iter_mut().enumerate() {
                let d = self.q[nqb + k];
                let body = k + 1;
                let past = springs
                    .iter()
                    .filter(|s| s.body == body)
                    .any(|s| s.law.knee.is_some_and(|knee| (d - s.law.free_length).abs() > knee));
                m.push(d - self.statics[k], past);
            }
        }
        self.rows += 1;
        self.last = t;
    }

    /// The rows taken so far.
    pub fn rows(&self) -> usize {
        self.rows
    }
}

/// Refuses a ride whose tires leave a tabulated road (a random road is a
/// table): beyond its ends the road is flat, and a ride measured there
/// would not be the road's. The tires move at the run's speed for
/// `end_time` from their places at the positions `q`.
///
/// # Errors
/// [`AnalysisError::OffTheRoad`] naming the tire and the distances.
pub fn check_road(model: &Model, q: &[f64], end_time: f64) -> Result<(), AnalysisError> {
    let tree = model.tree();
    let mut state = tree.new_state();
    tree.update_positions(&mut state, q);
    let travel = model.run().speed * end_time;
    for tire in model.tires() {
        let RoadProfile::Table(table) = &model.ground().tracks()[tire.track] else { continue };
        let points = table.points();
        let (first, last) = (points[0][0], points[points.len() - 1][0]);
        let ([start, _], _) = model.on_road(&model.tire_centre(tire, &state), &Vector3::zeros());
        let (a, b) = (start.min(start + travel), start.max(start + travel));
        if a < first - 1e-9 || b > last + 1e-9 {
            return Err(AnalysisError::OffTheRoad(format!(
                "tire '{}' runs from {a:.1} m to {b:.1} m along the road in {} s at {} m/s, \
                 but its road is tabulated only from {first} m to {last} m (flat beyond): \
                 lengthen the road, or shorten the run (--t-end)",
                vehsim_topology::escape(&tire.name),
                end_time,
                model.run().speed,
            )));
        }
    }
    Ok(())
}
