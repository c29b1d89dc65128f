//! The names of a model's generalized coordinates, and of the columns a
//! run writes (the output contracts of `shared/spec/paper-vehicle.md` and
//! `shared/spec/full-vehicle.md`).

use vehsim_kinematics::euler;

use crate::Space;

/// Names of the basebody's coordinates in a planar model (the paper's Eq. 3).
pub const BASEBODY_COORDINATES: [&str; 3] = ["x_B", "y_B", "theta_B"];

/// Names of the basebody's position coordinates in a spatial model: the
/// mass centre and the Euler parameters.
pub const SPATIAL_BASEBODY_COORDINATES: [&str; 7] =
    ["x_B", "y_B", "z_B", "e0_B", "e1_B", "e2_B", "e3_B"];

/// The columns a spatial run adds after the Euler parameters (roll, pitch
/// and yaw, Z-Y-X), and the names of the chassis' angular velocity.
const SPATIAL_DERIVED: [&str; 6] = ["roll_B", "pitch_B", "yaw_B", "wx_B", "wy_B", "wz_B"];

/// Every name a model's coordinates and output columns use, built once.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinates {
    space: Space,
    /// One per generalized position (`nq`).
    positions: Vec<String>,
    /// One per degree of freedom (`nv`): what a generalized force acts on.
    dofs: Vec<String>,
    velocities: Vec<String>,
    accelerations: Vec<String>,
    position_columns: Vec<String>,
}

impl Coordinates {
    /// The names for a model in `space` whose joint variables are `joints`,
    /// in body order.
    pub fn new(space: Space, joints: &[String]) -> Self {
        let owned = |names: &[&str]| names.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
        let suffixed = |names: &[String], suffix: &str| {
            names.iter().map(|n| format!("{n}{suffix}")).collect::<Vec<_>>()
        };
        let chain = |a: Vec<String>, b: Vec<String>| a.into_iter().chain(b).collect::<Vec<_>>();
        match space {
            Space::Planar => {
                let positions = chain(owned(&BASEBODY_COORDINATES), joints.to_vec());
                Self {
                    space,
                    dofs: positions.clone(),
                    velocities: suffixed(&positions, "_dot"),
                    accelerations: suffixed(&positions, "_ddot"),
                    position_columns: positions.clone(),
                    positions,
                }
            }
            Space::Spatial => {
                let base = owned(&SPATIAL_BASEBODY_COORDINATES);
                let [roll, pitch, yaw, wx, wy, wz] = SPATIAL_DERIVED.map(String::from);
                let linear = base[..3].to_vec();
                let angular = vec![wx, wy, wz];
                Self {
                    space,
                    positions: chain(base.clone(), joints.to_vec()),
                    dofs: chain(chain(linear.clone(), angular.clone()), joints.to_vec()),
                    velocities: chain(
                        chain(suffixed(&linear, "_dot"), angular.clone()),
                        suffixed(joints, "_dot"),
                    ),
                    accelerations: chain(
                        chain(suffixed(&linear, "_ddot"), suffixed(&angular, "_dot")),
                        suffixed(joints, "_ddot"),
                    ),
                    position_columns: chain(chain(base, vec![roll, pitch, yaw]), joints.to_vec()),
                }
            }
        }
    }

    /// The names a joint coordinate may not take in `space` (the
    /// basebody's and the derived columns').
    pub fn reserved(space: Space) -> Vec<&'static str> {
        match space {
            Space::Planar => BASEBODY_COORDINATES.to_vec(),
            Space::Spatial => {
                SPATIAL_BASEBODY_COORDINATES.iter().chain(&SPATIAL_DERIVED).copied().collect()
            }
        }
    }

    /// One name per generalized position, in order.
    pub fn positions(&self) -> &[String] {
        &self.positions
    }

    /// One name per degree of freedom: the planar coordinates, or a spatial
    /// model's `x_B, y_B, z_B, wx_B, wy_B, wz_B` and joint variables.
    pub fn dofs(&self) -> &[String] {
        &self.dofs
    }

    /// The velocity columns (`NAME_dot`; a spatial chassis' `wx_B` ...).
    pub fn velocities(&self) -> &[String] {
        &self.velocities
    }

    /// The acceleration columns (`NAME_ddot`; a spatial chassis' `wx_B_dot` ...).
    pub fn accelerations(&self) -> &[String] {
        &self.accelerations
    }

    /// The position columns: the positions, and a spatial chassis' roll,
    /// pitch and yaw after its Euler parameters.
    pub fn position_columns(&self) -> &[String] {
        &self.position_columns
    }

    /// Writes the position columns of the positions `q` into `out`.
    ///
    /// # Panics
    /// If `out` is not as long as [`position_columns`](Self::position_columns).
    #[inline]
    pub fn write_positions(&self, q: &[f64], out: &mut [f64]) {
        match self.space {
            Space::Planar => out.copy_from_slice(q),
            Space::Spatial => {
                out[..7].copy_from_slice(&q[..7]);
                out[7..10].copy_from_slice(&euler::roll_pitch_yaw(&q[3..7]));
                out[10..].copy_from_slice(&q[7..]);
            }
        }
    }

    /// The positions `q` of the position columns `columns`: the inverse of
    /// [`write_positions`](Self::write_positions) (a spatial row's roll,
    /// pitch and yaw are left out).
    ///
    /// # Panics
    /// If `columns` is not as long as
    /// [`position_columns`](Self::position_columns) or `q` as
    /// [`positions`](Self::positions).
    #[inline]
    pub fn read_positions(&self, columns: &[f64], q: &mut [f64]) {
        match self.space {
            Space::Planar => q.copy_from_slice(columns),
            Space::Spatial => {
                q[..7].copy_from_slice(&columns[..7]);
                q[7..].copy_from_slice(&columns[10..]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spatial_contract_columns() {
        let c = Coordinates::new(Space::Spatial, &["d_fl".into(), "d_fr".into()]);
        assert_eq!(
            c.position_columns().join(","),
            "x_B,y_B,z_B,e0_B,e1_B,e2_B,e3_B,roll_B,pitch_B,yaw_B,d_fl,d_fr"
        );
        assert_eq!(
            c.velocities().join(","),
            "x_B_dot,y_B_dot,z_B_dot,wx_B,wy_B,wz_B,d_fl_dot,d_fr_dot"
        );
        assert_eq!(
            c.accelerations().join(","),
            "x_B_ddot,y_B_ddot,z_B_ddot,wx_B_dot,wy_B_dot,wz_B_dot,d_fl_ddot,d_fr_ddot"
        );
        assert_eq!(c.positions().len(), 9);
        assert_eq!(c.dofs().len(), 8);
        let e = euler::from_roll_pitch_yaw(0.1, -0.2, 0.3);
        let q = [1.0, 2.0, 3.0, e[0], e[1], e[2], e[3], 0.4, 0.5];
        let mut out = [0.0; 12];
        c.write_positions(&q, &mut out);
        assert!((out[7] - 0.1).abs() < 1e-14 && (out[8] + 0.2).abs() < 1e-14);
        assert_eq!(&out[10..], &[0.4, 0.5]);
        let mut back = [0.0; 9];
        c.read_positions(&out, &mut back);
        assert_eq!(back, q);
    }

    #[test]
    fn the_planar_contract_columns() {
        let c = Coordinates::new(Space::Planar, &["d_2".into(), "d_3".into()]);
        assert_eq!(c.position_columns(), c.positions());
        assert_eq!(c.velocities()[2], "theta_B_dot");
        assert_eq!(c.accelerations()[4], "d_3_ddot");
    }
}
