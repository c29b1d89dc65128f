//! The frequency response of the linear model to the road under each track.

use std::f64::consts::PI;
use std::sync::Arc;

use nalgebra::{Complex, DMatrix, DVector, Vector3};
use vehsim_driver::Build;
use vehsim_forces::{Interpolation, RoadProfile, RoadTable};
use vehsim_model::{EquilibriumOptions, Formulation, Model, Space};

use crate::{AnalysisError, Damping, Linearization, accelerations, linear_model, linearize};

/// Transmissibilities over frequency: for each output and track, `|Y / H|`
/// at each frequency (an acceleration per metre of road height).
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Frequencies, Hz.
    pub frequency: Vec<f64>,
    /// `(name, magnitudes)`: `vertical_<track>` (m/s² per m at the
    /// point), `pitch_<track>` (rad/s² per m), and in 3-D `roll_<track>`;
    /// `<track>` is `road` for a one-track model, `left` and `right`
    /// otherwise.
    pub outputs: Vec<(String, Vec<f64>)>,
}

/// The road input of one tire: `∂q̈/∂h` and `∂q̈/∂ḣ` of the road height
/// under it, by central differences on the model with that tire on a road
/// of its own (raised by `±δ`, or sloping by `±ε` at 1 m/s).
fn road_input<B: Build>(
    model: &Model,
    build: &B,
    tire: usize,
    at: f64,
    q: &[f64],
    v: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), AnalysisError> {
    let (delta, slope) = (1e-6, 1e-6);
    let table = |points: [[f64; 2]; 2]| {
        RoadProfile::Table(
            RoadTable::new(&points, Interpolation::Linear).expect("two increasing points"),
        )
    };
    let evaluate = |profile: RoadProfile| -> Result<Vec<f64>, AnalysisError> {
        let mut f = build.build(Arc::new(model.with_tire_road(tire, profile)))?;
        let method = f.name();
        accelerations(&mut f, q, v).map_err(|source| AnalysisError::Dynamics { method, source })
    };
    let difference = |plus: Vec<f64>, minus: Vec<f64>, by: f64| -> Vec<f64> {
        plus.iter().zip(&minus).map(|(p, m)| (p - m) / (2.0 * by)).collect()
    };
    let raised = difference(
        evaluate(table([[-1e7, delta], [1e7, delta]]))?,
        evaluate(table([[-1e7, -delta], [1e7, -delta]]))?,
        delta,
    );
    // A slope ε under the tire moving at 1 m/s is a road rate ḣ = ε.
    let span = 1e3;
    let sloped = difference(
        evaluate(table([[at - span, -span * slope], [at + span, span * slope]]))?,
        evaluate(table([[at - span, span * slope], [at + span, -span * slope]]))?,
        slope,
    );
    Ok((raised, sloped))
}

/// The transmissibility from the road height under each track to the
/// chassis' vertical acceleration at `point` (chassis frame, from its mass
/// centre) and its pitch (and, in 3-D, roll) acceleration, at the
/// frequencies `frequency` (Hz), the vehicle moving at `speed`: each
/// wheel's input delayed by its distance along the road, `e^{jω s_k / V}`.
///
/// The linear model is `build`'s formulation of the model on flat ground
/// with linear dampers (`damping`), about its static equilibrium; each
/// tire's road input (`∂q̈/∂h`, `∂q̈/∂ḣ`) comes from central differences on
/// the model with that tire on a road of its own, raised by `±δ` or
/// sloping by `±ε` at 1 m/s.
///
/// # Errors
/// When the speed is not positive, the model has no tire, the equilibrium
/// is not found or a formulation cannot be built or evaluated.
pub fn frequency_response<B: Build>(
    model: &Model,
    build: &B,
    damping: Damping,
    point: Vector3<f64>,
    speed: f64,
    frequency: &[f64],
) -> Result<Response, AnalysisError> {
    if !(speed > 0.0 && speed.is_finite()) {
        return Err(AnalysisError::Speed(speed));
    }
    if model.tires().is_empty() {
        return Err(AnalysisError::NoTire);
    }
    if model.loops().closure().held_rows() > 0 {
        return Err(AnalysisError::Held);
    }
    let linear = linear_model(model, damping);
    let eq = linear.static_equilibrium(model.run().start_x, &EquilibriumOptions::default())?;
    let n = linear.dof();
    // At 1 m/s along the heading: the state about which a road slope is a
    // road rate (the linear model itself does not depend on the speed on
    // flat ground).
    let mut v = vec![0.0; n];
    let heading = linear.run().heading;
    v[0] = heading.cos();
    if linear.space() == Space::Spatial {
        v[1] = heading.sin();
    }
    let mut f = build.build(Arc::new(linear.clone()))?;
    // In the chart's coordinates (every one, for a tree; with loops the
    // independent ones, a moving basebody's first): the inputs and outputs
    // below are read at them.
    let Linearization { a, coordinates, .. } = linearize(&mut f, &eq.q, &v, crate::STEP)?;
    let chart = |full: Vec<f64>| -> Vec<f64> { coordinates.iter().map(|&c| full[c]).collect() };

    // Where each tire is along the road, and its inputs.
    let tree = linear.tree();
    let mut state = tree.new_state();
    tree.update(&mut state, &eq.q, &vec![0.0; n]);
    let mut inputs = Vec::with_capacity(linear.tires().len());
    for (k, tire) in linear.tires().iter().enumerate() {
        let centre = linear.tire_centre(tire, &state);
        let ([s, _], _) = linear.on_road(&centre, &Vector3::zeros());
        let (raised, sloped) = road_input(&linear, build, k, s, &eq.q, &v)?;
        inputs.push((tire.track, s, chart(raised), chart(sloped)));
    }

    // The outputs as rows on q̈: the point's height (its gradient in
    // tangent coordinates, by differences), pitch and roll.
    let height = |q: &[f64]| -> f64 {
        let mut st = tree.new_state();
        tree.update_positions(&mut st, q);
        let b = st.body(0);
        linear.space().height(&(b.origin + b.rotation * point))
    };
    let mut gradient = vec![0.0; n];
    let (mut qp, mut qm, mut dir) = (eq.q.clone(), eq.q.clone(), vec![0.0; n]);
    for k in 0..n {
        dir.fill(0.0);
        dir[k] = 1.0;
        tree.integrate_configuration(&eq.q, &dir, 1e-6, &mut qp);
        tree.integrate_configuration(&eq.q, &dir, -1e-6, &mut qm);
        gradient[k] = (height(&qp) - height(&qm)) / 2e-6;
    }
    // The chassis' height depends on its own coordinates alone, which are
    // the chart's first (never solved from the others).
    let gradient = chart(gradient);
    let n = coordinates.len();
    let unit = |k: usize| (0..n).map(|j| if j == k { 1.0 } else { 0.0 }).collect::<Vec<f64>>();
    let mut rows: Vec<(&str, Vec<f64>)> = vec![("vertical", gradient)];
    match linear.space() {
        Space::Planar => rows.push(("pitch", unit(2))),
        Space::Spatial => {
            rows.push(("pitch", unit(4)));
            rows.push(("roll", unit(3)));
        }
    }
    let tracks = linear.ground().tracks().len();
    let track_name = |t: usize| match (linear.space(), tracks) {
        (Space::Planar, _) | (_, 1) => "road".to_owned(),
        _ => vehsim_forces::Track::ALL[t].name().to_owned(),
    };
    let mut outputs: Vec<(String, Vec<f64>)> = Vec::new();
    for (name, _) in &rows {
        for t in 0..tracks {
            outputs
                .push((format!("{name}_{}", track_name(t)), Vec::with_capacity(frequency.len())));
        }
    }
    let big_a: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    for &f_hz in frequency {
        let w = 2.0 * PI * f_hz;
        let system =
            DMatrix::<Complex<f64>>::identity(2 * n, 2 * n) * Complex::new(0.0, w) - &big_a;
        let lu = system.lu();
        let mut per_track = vec![DVector::<Complex<f64>>::zeros(n); tracks];
        for (track, s, raised, sloped) in &inputs {
            let mut b = DVector::<Complex<f64>>::zeros(2 * n);
            for r in 0..n {
                b[n + r] = Complex::new(raised[r], w * sloped[r]);
            }
            let Some(x) = lu.solve(&b) else {
                return Err(AnalysisError::Eigen(format!("jωI - A is singular at {f_hz} Hz")));
            };
            // q̈ = (jω x) in the velocity rows; the wheel sees the road
            // e^{jω s / V} ahead of the reference.
            let delay = Complex::new(0.0, w * s / speed).exp();
            for r in 0..n {
                per_track[*track][r] += x[n + r] * Complex::new(0.0, w) * delay;
            }
        }
        let mut column = 0;
        for (_, row) in &rows {
            for acc in per_track.iter().take(tracks) {
                let y: Complex<f64> = row.iter().zip(acc.iter()).map(|(c, x)| x * *c).sum();
                outputs[column].1.push(y.norm());
                column += 1;
            }
        }
    }
    Ok(Response { frequency: frequency.to_vec(), outputs })
}
