//! The paper's figures: Figs. 9-12, or the spatial study's.

use std::path::{Path, PathBuf};

use plotters::style::RGBColor;
use vehsim_forces::{Road, RoadProfile, Track};
use vehsim_model::{Model, Space};

use super::{Figure, Line, Scale, style, write_all};
use crate::Error;
use crate::compare::Comparison;

/// The range of distances where `profile` is not flat, if anywhere.
fn uneven(profile: &RoadProfile) -> Option<(f64, f64)> {
    match profile {
        RoadProfile::Bump(bump) => {
            Some((bump.start - 0.5 * bump.length, bump.start + 1.5 * bump.length))
        }
        RoadProfile::Table(t) => {
            let p = t.points();
            Some((p[0][0], p[p.len() - 1][0]))
        }
        RoadProfile::Flat => None,
    }
}

/// The road under the run: where it is not flat, or the travelled range;
/// one line per track.
fn road_figure(model: &Model, comparison: &Comparison, file: &'static str, title: &str) -> Figure {
    let travelled = comparison.reference().trajectory.column("x_B").unwrap_or_default();
    let (start, end) =
        (travelled.first().copied().unwrap_or(0.0), travelled.last().copied().unwrap_or(1.0));
    let tracks = model.ground().tracks();
    let (a, b) = tracks
        .iter()
        .filter_map(uneven)
        .reduce(|(a0, b0), (a1, b1)| (a0.min(a1), b0.max(b1)))
        .unwrap_or((start - 2.0, end + 2.0));
    let lines = tracks
        .iter()
        .enumerate()
        .map(|(k, profile)| Line {
            label: Some(match tracks.len() {
                1 => "h(x)".into(),
                _ => format!("{} track", Track::ALL[k].name()),
            }),
            points: (0..=800)
                .map(|j| a + (b - a) * j as f64 / 800.0)
                .map(|x| (x, profile.height(x)))
                .collect(),
            colour: if k == 0 { RGBColor(20, 20, 20) } else { RGBColor(31, 119, 180) },
            dash: if k == 0 { (0, 0) } else { (14, 8) },
        })
        .collect();
    Figure {
        file: file.into(),
        title: format!("{title} ({})", vehsim_topology::escape(&comparison.model)),
        x_label: match model.space() {
            Space::Planar => "x (m)",
            Space::Spatial => "distance along the road (m)",
        }
        .into(),
        y_label: "road height h (m)".into(),
        scale: Scale::Linear,
        lines,
        notes: Vec::new(),
    }
}

fn response_figure(
    comparison: &Comparison,
    file: &str,
    title: &str,
    column: &str,
    y_label: &str,
) -> Figure {
    let lines = comparison
        .runs
        .iter()
        .rev() // the recursive formula first, underneath the dashed lines
        .map(|r| {
            let t = r.trajectory.column("t").unwrap_or_default();
            let y = r.trajectory.column(column).unwrap_or_default();
            let (colour, dash) = style(r.method);
            Line {
                label: Some(r.method.name().to_owned()),
                points: t.into_iter().zip(y).collect(),
                colour,
                dash,
            }
        })
        .collect();
    Figure {
        file: file.into(),
        title: format!("{title} ({})", vehsim_topology::escape(&comparison.model)),
        x_label: "t (s)".into(),
        y_label: y_label.into(),
        scale: Scale::Linear,
        lines,
        notes: Vec::new(),
    }
}

/// Figs. 9-12 of the paper.
fn planar_figures(model: &Model, comparison: &Comparison) -> Vec<Figure> {
    vec![
        road_figure(model, comparison, "fig09-road-profile", "Fig. 9  Road profile"),
        response_figure(
            comparison,
            "fig10-vertical-acceleration",
            "Fig. 10  Vertical acceleration of chassis",
            "y_B_ddot",
            "d²y_B/dt² (m/s²)",
        ),
        response_figure(
            comparison,
            "fig11-vertical-velocity",
            "Fig. 11  Vertical velocity of chassis",
            "y_B_dot",
            "dy_B/dt (m/s)",
        ),
        response_figure(
            comparison,
            "fig12-vertical-position",
            "Fig. 12  Vertical position of chassis",
            "y_B",
            "y_B (m)",
        ),
    ]
}

/// The spatial study's figures: the tracks, and the chassis' height,
/// roll, pitch and vertical acceleration.
fn spatial_figures(model: &Model, comparison: &Comparison) -> Vec<Figure> {
    vec![
        road_figure(model, comparison, "road-profiles", "Road profile of each track"),
        response_figure(
            comparison,
            "chassis-height",
            "Height of the chassis' mass centre",
            "z_B",
            "z_B (m)",
        ),
        response_figure(
            comparison,
            "chassis-roll",
            "Roll of the chassis",
            "roll_B",
            "roll_B (rad)",
        ),
        response_figure(
            comparison,
            "chassis-pitch",
            "Pitch of the chassis (positive nose down)",
            "pitch_B",
            "pitch_B (rad)",
        ),
        response_figure(
            comparison,
            "chassis-vertical-acceleration",
            "Vertical acceleration of the chassis",
            "z_B_ddot",
            "d²z_B/dt² (m/s²)",
        ),
    ]
}

/// Writes Figs. 9-12 (a spatial model: the tracks, and the chassis'
/// height, roll, pitch and vertical acceleration) into `dir` (created if
/// missing) as PNG and SVG and returns the files written. Each file
/// appears only once complete.
///
/// # Errors
/// [`Error::Write`] when `dir` or a file cannot be written, or a figure
/// cannot be drawn.
pub fn write_figures(
    dir: &Path,
    model: &Model,
    comparison: &Comparison,
) -> Result<Vec<PathBuf>, Error> {
    let held = model.loops().closure().held_rows() > 0;
    let mut figures = match (held, model.space()) {
        (true, _) => Vec::new(),
        (false, Space::Planar) => planar_figures(model, comparison),
        (false, Space::Spatial) => spatial_figures(model, comparison),
    };
    figures.extend(independent_figures(model, comparison));
    write_all(dir, &figures)
}

/// With loops, one figure per independent joint coordinate of the chart at
/// the run's start (the HMMWV's lower arms, Andrews' crank): the
/// coordinates the methods integrate, or from which they place the others.
fn independent_figures(model: &Model, comparison: &Comparison) -> Vec<Figure> {
    if model.loops().is_empty() {
        return Vec::new();
    }
    let q = &comparison.reference().trajectory.equilibrium.q;
    let Ok(chart) = model.chart(q) else { return Vec::new() };
    let names = model.names();
    let nv0 = model.tree().basebody().nv();
    chart
        .independent()
        .iter()
        .filter(|&&k| k >= nv0)
        .map(|&k| {
            let name = &names.dofs()[k];
            let unit = match model.tree().joint(k - nv0 + 1).kind {
                vehsim_kinematics::JointKind::Revolute => "rad",
                vehsim_kinematics::JointKind::Translational => "m",
            };
            response_figure(
                comparison,
                &format!("joint-{name}"),
                &format!("Joint coordinate {}", vehsim_topology::escape(name)),
                name,
                &format!("{} ({unit})", vehsim_topology::escape(name)),
            )
        })
        .collect()
}
