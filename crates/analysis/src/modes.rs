//! Modes of the linear model: frequencies, damping ratios, shapes, names.

use std::f64::consts::PI;

use serde::Serialize;
use vehsim_kinematics::JointKind;
use vehsim_model::{Model, Space};

use crate::{AnalysisError, Linearization};

/// One mode of the linear model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Its dominant coordinates: `bounce`, `pitch`, `roll`, `<body> hop`
    /// ..., joined by ` + ` when two share the kinetic energy; a rigid
    /// mode's coordinate (`forward`, `lateral`, `yaw`).
    pub name: String,
    /// The natural frequency `|λ| / 2π`, Hz (0 for a rigid mode).
    pub frequency_hz: f64,
    /// `ζ = -Re λ / |λ|` (1 for a real eigenvalue, 0 for a rigid mode).
    pub damping_ratio: f64,
    /// A rigid-body mode: a coordinate nothing restores (the forward
    /// motion; in 3-D also lateral and yaw).
    pub rigid: bool,
    /// The shape: each coordinate's displacement, the dominant one 1.
    pub shape: Vec<(String, f64)>,
}

/// What each coordinate is called in a mode's name.
fn labels(model: &Model) -> Vec<String> {
    let base: Vec<&str> = match model.space() {
        Space::Planar => vec!["forward", "bounce", "pitch"],
        Space::Spatial => vec!["forward", "lateral", "bounce", "roll", "pitch", "yaw"],
    };
    let tree = model.tree();
    let mut names: Vec<String> = base.iter().map(|s| (*s).to_owned()).collect();
    for i in 1..tree.len() {
        let body = &model.bodies()[i].name;
        names.push(match tree.joint(i).kind {
            JointKind::Translational => format!("{body} hop"),
            JointKind::Revolute => format!("{body} rotation"),
        });
    }
    names
}

/// The kinetic energy weights `M_kk = 2 T(e_k)` of each degree of freedom
/// at `q` (the generalized mass matrix's diagonal).
fn weights(model: &Model, q: &[f64]) -> Vec<f64> {
    let tree = model.tree();
    let mut state = tree.new_state();
    let n = model.dof();
    let joints = tree.basebody().nq();
    (0..n)
        .map(|k| {
            let mut v = vec![0.0; n];
            v[k] = 1.0;
            tree.update(&mut state, q, &v);
            2.0 * model.energy(&state, &q[joints..]).kinetic
        })
        .collect()
}

/// The modes of `linear` (of `model`), rigid ones first, then by frequency.
///
/// A cyclic coordinate (its column of `∂q̈/∂q` and of `∂q̈/∂q̇` zero to
/// round-off: the forward motion on flat ground, and lateral and yaw in
/// 3-D) is a rigid-body mode; its two zero eigenvalues are set aside. The
/// other eigenvalues in the upper half plane are the oscillating modes;
/// real ones are reported with a damping ratio of 1.
///
/// # Errors
/// [`AnalysisError::Eigen`] when the eigenvalue solver fails.
pub fn modes(linear: &Linearization, model: &Model) -> Result<Vec<Mode>, AnalysisError> {
    let n = linear.dof();
    let a = &linear.a;
    let scale = a.view((n, 0), (n, 2 * n)).amax().max(1e-300);
    let labels = labels(model);
    let names = model.dof_names();
    let weight = weights(model, &linear.q);
    let cyclic: Vec<usize> = (0..n)
        .filter(|&k| {
            (0..n).all(|r| {
                a[(n + r, k)].abs() <= 1e-9 * scale && a[(n + r, n + k)].abs() <= 1e-9 * scale
            })
        })
        .collect();
    let mut out: Vec<Mode> = cyclic
        .iter()
        .map(|&k| Mode {
            name: labels[k].clone(),
            frequency_hz: 0.0,
            damping_ratio: 0.0,
            rigid: true,
            shape: names
                .iter()
                .enumerate()
                .map(|(j, c)| (c.clone(), if j == k { 1.0 } else { 0.0 }))
                .collect(),
        })
        .collect();

    let m = faer::Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| a[(i, j)]);
    let eigen = m.eigen().map_err(|e| AnalysisError::Eigen(format!("{e:?}")))?;
    let (s, u) = (eigen.S(), eigen.U());
    let values: Vec<(f64, f64)> =
        (0..2 * n).map(|i| (s.column_vector()[i].re, s.column_vector()[i].im)).collect();
    // Set the rigid coordinates' zero eigenvalues aside: the 2r smallest.
    let mut order: Vec<usize> = (0..2 * n).collect();
    order.sort_by(|&x, &y| {
        values[x].0.hypot(values[x].1).total_cmp(&values[y].0.hypot(values[y].1))
    });
    let kept = &order[2 * cyclic.len()..];
    let mut oscillating = Vec::new();
    for &i in kept {
        let (re, im) = values[i];
        let modulus = re.hypot(im);
        if im < -1e-9 * modulus {
            continue; // the conjugate of a mode counted with its partner
        }
        let real = im.abs() <= 1e-9 * modulus;
        // The shape: the position part, scaled so that the component of
        // the largest kinetic energy is 1.
        let component = |k: usize| (u[(k, i)].re, u[(k, i)].im);
        let energy = |k: usize| {
            let (x, y) = component(k);
            weight[k] * (x * x + y * y)
        };
        let dominant = (0..n).max_by(|&x, &y| energy(x).total_cmp(&energy(y))).unwrap_or(0);
        let (dr, di) = component(dominant);
        let d2 = dr * dr + di * di;
        let shape: Vec<(String, f64)> = (0..n)
            .map(|k| {
                let (x, y) = component(k);
                // Re(x / d).
                (names[k].clone(), if d2 > 0.0 { (x * dr + y * di) / d2 } else { 0.0 })
            })
            .collect();
        let mut ranked: Vec<usize> = (0..n).filter(|k| !cyclic.contains(k)).collect();
        ranked.sort_by(|&x, &y| energy(y).total_cmp(&energy(x)));
        let mut name = labels[ranked[0]].clone();
        if let Some(&second) = ranked.get(1)
            && energy(second) >= 0.5 * energy(ranked[0])
        {
            name = format!("{name} + {}", labels[second]);
        }
        oscillating.push(Mode {
            name,
            frequency_hz: modulus / (2.0 * PI),
            damping_ratio: if real { 1.0 } else { -re / modulus },
            rigid: false,
            shape,
        });
    }
    oscillating.sort_by(|x, y| x.frequency_hz.total_cmp(&y.frequency_hz));
    out.extend(oscillating);
    Ok(out)
}
