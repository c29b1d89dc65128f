//! The paper vehicle's equations of motion specialized by hand: every
//! number of `shared/spec/paper-vehicle.md` a constant, the wheels
//! eliminated onto the chassis by a Schur complement, one 3 × 3 LDLᵀ. No
//! model, no generality: the reference for "what one core can do" in the
//! benchmarks, measured in the same run as the four methods. A test
//! (`tests/hand_coded.rs`) keeps it equal to the recursive formula.

use std::f64::consts::PI;

use vehsim::integrate::{OdeSystem, Rk4};

const CHASSIS_MASS: f64 = 1427.25;
const CHASSIS_INERTIA: f64 = 6917.6;
const WHEEL_MASS: f64 = 118.5;
const WHEEL_INERTIA: f64 = 1.333;
const G: f64 = 9.81;
const SPRING: f64 = 2.764e5;
const TIRE_STIFFNESS: f64 = 2.82e5;
const TIRE_DAMPING: f64 = 925.0;
const RADIUS: f64 = 0.6;

/// Height and slope of the spec's bump at `x`.
#[inline]
fn bump(x: f64) -> (f64, f64) {
    if (3.2..=4.4).contains(&x) {
        let w = 2.0 * PI / 1.2;
        let (s, c) = (w * (x - 3.2)).sin_cos();
        (0.05 * (1.0 - c), 0.05 * w * s)
    } else {
        (0.0, 0.0)
    }
}

/// One evaluation of the paper vehicle's state derivative, hand-specialized:
/// `x = [x_B, y_B, θ_B, d_2, d_3, ẋ_B, ẏ_B, θ̇_B, ḋ_2, ḋ_3]`.
#[inline(never)]
pub fn derivative(x: &[f64; 10], dx: &mut [f64; 10]) {
    let (xb, yb, theta) = (x[0], x[1], x[2]);
    let (vx, vy, w) = (x[5], x[6], x[7]);
    let (s, c) = theta.sin_cos();
    // The chassis block M_BB and Q_B, condensed wheel by wheel.
    let mut m = [[CHASSIS_MASS, 0.0, 0.0], [0.0, CHASSIS_MASS, 0.0], [0.0, 0.0, CHASSIS_INERTIA]];
    let mut rhs = [0.0, -CHASSIS_MASS * G, 0.0];
    let mut coupling = [[0.0f64; 3]; 2];
    let mut wheel_rhs = [0.0f64; 2];
    for (k, attachment_x) in [1.2f64, -1.6].into_iter().enumerate() {
        let (d, dd) = (x[3 + k], x[8 + k]);
        // Wheel centre p = s + u d with u = (0, -1), chassis frame.
        let (px, py) = (attachment_x, -0.2 - d);
        let (apx, apy) = (c * px - s * py, s * px + c * py);
        let (aux, auy) = (s, -c);
        let (cx, cy) = (xb + apx, yb + apy);
        let (cvx, cvy) = (vx - w * apy + aux * dd, vy + w * apx + auy * dd);
        let (h, slope) = bump(cx);
        let (pen, pen_rate) = (RADIUS - (cy - h), slope * cvx - cvy);
        let tire =
            if pen > 0.0 { (TIRE_STIFFNESS * pen + TIRE_DAMPING * pen_rate).max(0.0) } else { 0.0 };
        let dl = d - 0.5;
        let spring = if dl.abs() <= 0.15 {
            SPRING * dl
        } else {
            dl.signum() * (0.15 * SPRING + 3.0 * SPRING * (dl.abs() - 0.15))
        };
        let damper = if dd > 0.0 { 1549.8 * dd } else { 4971.0 * dd };
        let (fx, fy) = (0.0, tire - WHEEL_MASS * G);
        // Velocity products: -ω² A p + 2 ω ḋ E A u.
        let (bx, by) = (-w * w * apx - 2.0 * w * dd * auy, -w * w * apy + 2.0 * w * dd * aux);
        let (eapx, eapy) = (-apy, apx);
        m[0][0] += WHEEL_MASS;
        m[1][1] += WHEEL_MASS;
        m[0][2] += WHEEL_MASS * eapx;
        m[2][0] += WHEEL_MASS * eapx;
        m[1][2] += WHEEL_MASS * eapy;
        m[2][1] += WHEEL_MASS * eapy;
        m[2][2] += WHEEL_MASS * (px * px + py * py) + WHEEL_INERTIA;
        let col = [WHEEL_MASS * aux, WHEEL_MASS * auy, WHEEL_MASS * (eapx * aux + eapy * auy)];
        let (gx, gy) = (fx - WHEEL_MASS * bx, fy - WHEEL_MASS * by);
        rhs[0] += gx;
        rhs[1] += gy;
        rhs[2] += eapx * gx + eapy * gy;
        let q_s = aux * gx + auy * gy - spring - damper;
        for (row, r) in m.iter_mut().zip(rhs.iter_mut()).zip(col) {
            let ((mrow, r), ci) = (row, r);
            for (mij, cj) in mrow.iter_mut().zip(col) {
                *mij -= ci * cj / WHEEL_MASS;
            }
            *r -= ci * q_s / WHEEL_MASS;
        }
        coupling[k] = col;
        wheel_rhs[k] = q_s;
    }
    // 3 × 3 LDLᵀ of the condensed chassis block.
    let d0 = m[0][0];
    let (l10, l20) = (m[1][0] / d0, m[2][0] / d0);
    let d1 = m[1][1] - l10 * m[1][0];
    let l21 = (m[2][1] - l20 * m[1][0]) / d1;
    let d2 = m[2][2] - l20 * m[2][0] - l21 * l21 * d1;
    let y1 = rhs[1] - l10 * rhs[0];
    let y2 = rhs[2] - l20 * rhs[0] - l21 * y1;
    let a2 = y2 / d2;
    let a1 = y1 / d1 - l21 * a2;
    let a0 = rhs[0] / d0 - l10 * a1 - l20 * a2;
    dx[..5].copy_from_slice(&x[5..]);
    dx[5..8].copy_from_slice(&[a0, a1, a2]);
    for (k, col) in coupling.iter().enumerate() {
        dx[8 + k] = (wheel_rhs[k] - col[0] * a0 - col[1] * a1 - col[2] * a2) / WHEEL_MASS;
    }
}

/// The state `[q, q̇]` of [`derivative`] from the five positions `q` and
/// rates `v` (in the model's coordinate order).
///
/// # Panics
/// If `q` or `v` does not hold five numbers.
pub fn state(q: &[f64], v: &[f64]) -> [f64; 10] {
    let mut x = [0.0; 10];
    x[..5].copy_from_slice(q);
    x[5..].copy_from_slice(v);
    x
}

/// [`derivative`] as an [`OdeSystem`] of dimension 10, for the RK4 loop of
/// the full-run benchmark.
#[derive(Debug, Clone, Copy, Default)]
pub struct HandCoded;

impl OdeSystem for HandCoded {
    type Error = std::convert::Infallible;

    fn dimension(&self) -> usize {
        10
    }

    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Self::Error> {
        let (x, dx): (&[f64; 10], &mut [f64; 10]) =
            (x.try_into().expect("a state of 10"), dx.try_into().expect("a derivative of 10"));
        derivative(x, dx);
        Ok(())
    }
}

/// The spec's run with the hand-coded equations: `steps` RK4 steps of `h`
/// from `q0`, `v0` (the model's static equilibrium and forward speed,
/// computed by the caller), returning the final state. What the recursive
/// formula's full run is compared against: the same integrator, no
/// recording.
pub fn run(q0: &[f64], v0: &[f64], steps: usize, h: f64) -> [f64; 10] {
    let mut x = state(q0, v0);
    let mut rk4 = Rk4::new(10);
    for k in 0..steps {
        let Ok(()) = rk4.step(&mut HandCoded, k as f64 * h, &mut x, h);
    }
    x
}
