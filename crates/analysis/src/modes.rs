//! Modes of the linear model: frequencies, damping ratios, shapes, names.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use serde::Serialize;
use vehsim_kinematics::JointKind;
use vehsim_model::{Model, Space};

use crate::{AnalysisError, Linearization};

/// One mode of the linear model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Its dominant coordinates: `bounce`, `pitch`, `roll`, `<body> hop`
    /// (a translational joint, or a revolute one carrying one wheel's
    /// tire below it: `<the tire's body> hop`), `<body> rotation`; every coordinate with at least half the largest
    /// kinetic energy, joined by ` + ` (in phase) or ` - ` (in antiphase);
    /// a rigid mode's coordinate (`forward`, `lateral`, `yaw`).
    pub name: String,
    /// The natural frequency `|λ| / 2π`, Hz (0 for a rigid mode).
    pub frequency_hz: f64,
    /// `ζ = -Re λ / |λ|`: 1 for a real negative eigenvalue (an overdamped
    /// motion), −1 for a real positive one (a divergence: the equilibrium
    /// is unstable, as a four-bar chain's upright one), 0 for a rigid mode.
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
    let topology = model.topology();
    let mut names: Vec<String> = base.iter().map(|s| (*s).to_owned()).collect();
    for i in 1..tree.len() {
        let body = &model.bodies()[i].name;
        // A revolute joint that carries one wheel (a control arm: the
        // tire's body hangs below it) moves that wheel: its hop.
        let mut wheels = model.tires().iter().filter(|t| topology.on_path(t.body, i));
        let wheel = match (wheels.next(), wheels.next()) {
            (Some(t), None) if t.body != i => Some(&model.bodies()[t.body].name),
            _ => None,
        };
        names.push(match (tree.joint(i).kind, wheel) {
            (JointKind::Translational, _) => format!("{body} hop"),
            (JointKind::Revolute, Some(wheel)) => format!("{wheel} hop"),
            (JointKind::Revolute, None) => format!("{body} rotation"),
        });
    }
    names
}

/// The kinetic energy weights `2 T(r_k)` of each coordinate of `linear`
/// (the generalized mass matrix's diagonal; `r_k` its tangent: the tree
/// velocities of a unit rate of coordinate `k`).
fn weights(model: &Model, linear: &Linearization) -> Vec<f64> {
    let tree = model.tree();
    let mut state = tree.new_state();
    let joints = tree.basebody().nq();
    let q = &linear.q;
    (0..linear.dof())
        .map(|k| {
            let v: Vec<f64> = linear.tangent.column(k).iter().copied().collect();
            tree.update(&mut state, q, &v);
            2.0 * model.energy(&state, &q[joints..]).kinetic
        })
        .collect()
}

/// The rigid-body directions of `a` (`2n × 2n`): the null space of
/// `[∂q̈/∂q; ∂q̈/∂q̇]`, displacements that neither restore nor damp. Each is
/// returned as `(pivot, direction)` in the unique basis whose pivot
/// coordinates are 1 in their own direction and 0 in the others (reduced
/// row echelon form with complete pivoting), in pivot order: on flat
/// ground `x_B`, and in 3-D also `y_B` and the yaw about the global
/// vertical (mostly `wz_B`, with a little `wx_B` when the chassis is
/// pitched at equilibrium).
fn rigid_directions(a: &DMatrix<f64>, n: usize) -> Vec<(usize, Vec<f64>)> {
    let mut stacked = DMatrix::zeros(2 * n, n);
    for r in 0..n {
        for c in 0..n {
            stacked[(r, c)] = a[(n + r, c)];
            stacked[(n + r, c)] = a[(n + r, n + c)];
        }
    }
    let svd = stacked.svd(false, true);
    let Some(vt) = svd.v_t else { return Vec::new() };
    let largest = svd.singular_values.max();
    let null: Vec<usize> =
        (0..n).filter(|&k| svd.singular_values[k] <= NULL * largest.max(1e-300)).collect();
    let mut basis = DMatrix::from_fn(null.len(), n, |i, j| vt[(null[i], j)]);
    let r = null.len();
    let mut pivots = Vec::with_capacity(r);
    for i in 0..r {
        let (mut row, mut col, mut best) = (i, 0, -1.0);
        for rr in i..r {
            for cc in (0..n).filter(|c| !pivots.contains(c)) {
                if basis[(rr, cc)].abs() > best {
                    (row, col, best) = (rr, cc, basis[(rr, cc)].abs());
                }
            }
        }
        basis.swap_rows(i, row);
        let p = basis[(i, col)];
        for j in 0..n {
            basis[(i, j)] /= p;
        }
        for rr in (0..r).filter(|&rr| rr != i) {
            let factor = basis[(rr, col)];
            for j in 0..n {
                basis[(rr, j)] -= factor * basis[(i, j)];
            }
        }
        pivots.push(col);
    }
    let mut directions: Vec<(usize, Vec<f64>)> = pivots
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            // Round-off below the null space's own accuracy is zero.
            let row = (0..n).map(|j| basis[(i, j)]).map(|v| if v.abs() < 1e-12 { 0.0 } else { v });
            (p, row.collect())
        })
        .collect();
    directions.sort_by_key(|(p, _)| *p);
    directions
}

/// A singular value of `[∂q̈/∂q; ∂q̈/∂q̇]` at most this fraction of the
/// largest is a rigid-body direction: far below any physical stiffness, far
/// above the linearization's error (1e-10 of the entries).
const NULL: f64 = 1e-8;

/// The modes of `linear` (of `model`), rigid ones first, then by frequency.
///
/// The rigid-body modes are the directions nothing restores or damps (the
/// null space of `[∂q̈/∂q; ∂q̈/∂q̇]`: the forward motion on flat ground,
/// and lateral and yaw in 3-D), each named by the coordinate it moves
/// most and shaped with that coordinate 1 and the other rigid modes'
/// coordinates 0 (yaw about the vertical: mostly `wz_B`, a little `wx_B`
/// on a chassis pitched at equilibrium); their two zero eigenvalues each
/// are set aside. The other eigenvalues in the upper half plane are the
/// oscillating modes; real ones are reported with a damping ratio of 1
/// (decaying) or −1 (growing).
///
/// # Errors
/// [`AnalysisError::Eigen`] when the eigenvalue solver fails.
pub fn modes(linear: &Linearization, model: &Model) -> Result<Vec<Mode>, AnalysisError> {
    let n = linear.dof();
    let a = &linear.a;
    let labels: Vec<String> = {
        let all = labels(model);
        linear.coordinates.iter().map(|&c| all[c].clone()).collect()
    };
    let names: Vec<String> =
        linear.coordinates.iter().map(|&c| model.dof_names()[c].clone()).collect();
    let weight = weights(model, linear);
    let rigid = rigid_directions(a, n);
    let cyclic: Vec<usize> = rigid.iter().map(|(p, _)| *p).collect();
    let mut out: Vec<Mode> = rigid
        .iter()
        .map(|(k, direction)| Mode {
            name: labels[*k].clone(),
            frequency_hz: 0.0,
            damping_ratio: 0.0,
            rigid: true,
            shape: names.iter().cloned().zip(direction.iter().copied()).collect(),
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
        // Energies rounded to 6 digits rank the coordinates, ties in the
        // coordinates' order: symmetric modes (a warp mode's four equal
        // wheels) get one dominant coordinate and one name whatever the
        // round-off of the formulation that found them.
        let largest = (0..n).map(energy).fold(0.0, f64::max).max(1e-300);
        let rank = |k: usize| (energy(k) / largest * 1e6).round() as u64;
        let dominant = (0..n).rev().max_by_key(|&k| rank(k)).unwrap_or(0);
        let (dr, di) = component(dominant);
        let d2 = dr * dr + di * di;
        let shape: Vec<(String, f64)> = (0..n)
            .map(|k| {
                let (x, y) = component(k);
                // Re(x / d).
                (names[k].clone(), if d2 > 0.0 { (x * dr + y * di) / d2 } else { 0.0 })
            })
            .collect();
        // Named by every coordinate holding at least half the largest
        // kinetic energy, the largest first, each after the sign of its
        // component (`front_wheel hop - rear_wheel hop`: the wheels in
        // antiphase).
        let mut ranked: Vec<usize> = (0..n).filter(|k| !cyclic.contains(k)).collect();
        ranked.sort_by_key(|&k| std::cmp::Reverse(rank(k)));
        let top = ranked.first().map_or(0, |&k| rank(k));
        let mut name = String::new();
        for &k in ranked.iter().take_while(|&&k| 2 * rank(k) >= top) {
            if !name.is_empty() {
                name.push_str(if shape[k].1 < 0.0 { " - " } else { " + " });
            }
            name.push_str(&labels[k]);
        }
        oscillating.push(Mode {
            name,
            frequency_hz: modulus / (2.0 * PI),
            damping_ratio: if real { -re.signum() } else { -re / modulus },
            rigid: false,
            shape,
        });
    }
    oscillating.sort_by(|x, y| x.frequency_hz.total_cmp(&y.frequency_hz));
    // Modes of one frequency (to 1e-6: a real pair ±λ of an unstable
    // equilibrium, a repeated mode) in one order whatever the round-off:
    // the most damped first.
    let mut start = 0;
    while start < oscillating.len() {
        let f = oscillating[start].frequency_hz;
        let end = (start..oscillating.len())
            .find(|&k| oscillating[k].frequency_hz > f * (1.0 + 1e-6))
            .unwrap_or(oscillating.len());
        oscillating[start..end].sort_by(|x, y| y.damping_ratio.total_cmp(&x.damping_ratio));
        start = end;
    }
    out.extend(oscillating);
    Ok(out)
}

/// How far the modes of several formulations are apart: the formulations
/// are rewrites of one set of equations, so their modes must agree.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModeDifference {
    /// The largest relative difference of a natural frequency.
    pub frequency: f64,
    /// The largest difference of a damping ratio.
    pub damping_ratio: f64,
    /// The largest difference of a mode shape's component (the dominant
    /// component is 1); modes of a repeated frequency, whose shapes are any
    /// combination within their eigenspace, are left out.
    pub shape: f64,
}

impl ModeDifference {
    /// The tolerance the formulations' modes are held to (relative
    /// frequency, damping ratio and shape component).
    pub const TOLERANCE: f64 = 1e-6;

    /// Whether every difference is within [`TOLERANCE`](Self::TOLERANCE).
    pub fn within_tolerance(&self) -> bool {
        self.frequency <= Self::TOLERANCE
            && self.damping_ratio <= Self::TOLERANCE
            && self.shape <= Self::TOLERANCE
    }
}

/// The largest differences between `reference`'s modes and each of
/// `others`, mode by mode in order.
///
/// # Errors
/// A one-line description when two sets differ in their number of modes or
/// in which are rigid.
pub fn mode_difference(reference: &[Mode], others: &[&[Mode]]) -> Result<ModeDifference, String> {
    let mut d = ModeDifference::default();
    let repeated = |k: usize| {
        let f = reference[k].frequency_hz;
        reference.iter().enumerate().any(|(j, m)| {
            j != k && !m.rigid && (m.frequency_hz - f).abs() <= 1e-6 * f.abs().max(1e-300)
        })
    };
    for other in others {
        if other.len() != reference.len() {
            return Err(format!(
                "one formulation finds {} modes and another {}",
                reference.len(),
                other.len()
            ));
        }
        for (k, (a, b)) in reference.iter().zip(other.iter()).enumerate() {
            if a.rigid != b.rigid {
                return Err(format!(
                    "mode {} ({}) is rigid by one formulation and not by another",
                    k + 1,
                    a.name
                ));
            }
            if a.rigid {
                continue;
            }
            d.frequency = d.frequency.max((a.frequency_hz - b.frequency_hz).abs() / a.frequency_hz);
            d.damping_ratio = d.damping_ratio.max((a.damping_ratio - b.damping_ratio).abs());
            if !repeated(k) {
                for ((_, x), (_, y)) in a.shape.iter().zip(&b.shape) {
                    d.shape = d.shape.max((x - y).abs());
                }
            }
        }
    }
    Ok(d)
}
