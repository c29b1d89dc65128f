//! `vehsim kinematics --plot`: each K&C quantity against wheel travel, a
//! line per corner; with `--roll`, camber and toe against roll.

use std::path::{Path, PathBuf};

use vehsim_suspension::{RollCurve, TravelCurve, TravelPoint};

use super::{Figure, Line, PALETTE, Scale, write_all};
use crate::Error;

/// A figure of `value` (a point's quantity) against travel, one line per
/// corner that has it.
fn travel_figure(
    model: &str,
    curves: &[TravelCurve],
    file: &str,
    title: &str,
    y_label: &str,
    value: impl Fn(&TravelPoint) -> Option<f64>,
) -> Option<Figure> {
    let lines: Vec<Line> = curves
        .iter()
        .enumerate()
        .filter_map(|(k, c)| {
            let points: Vec<(f64, f64)> =
                c.points.iter().filter_map(|p| value(p).map(|v| (p.travel, v))).collect();
            let (colour, dash) = PALETTE[k % PALETTE.len()];
            (!points.is_empty()).then(|| Line {
                label: Some(vehsim_topology::escape(&c.corner).into_owned()),
                points,
                colour,
                dash,
            })
        })
        .collect();
    (!lines.is_empty()).then(|| Figure {
        file: file.to_owned(),
        title: format!("{title} ({})", vehsim_topology::escape(model)),
        x_label: "wheel travel z (m, + bump)".into(),
        y_label: y_label.to_owned(),
        scale: Scale::Linear,
        lines,
        notes: Vec::new(),
    })
}

/// Writes the K&C figures into `dir` (created if missing) as PNG and SVG
/// and returns the files written.
///
/// # Errors
/// [`Error::Write`] when `dir` or a file cannot be written.
pub fn write_kinematics_figures(
    dir: &Path,
    model: &str,
    curves: &[TravelCurve],
    rolls: &[RollCurve],
) -> Result<Vec<PathBuf>, Error> {
    let deg = f64::to_degrees;
    let mut figures: Vec<Figure> = [
        travel_figure(model, curves, "camber", "Camber", "camber (deg, + top outboard)", |p| {
            Some(deg(p.camber))
        }),
        travel_figure(model, curves, "toe", "Toe (bump steer)", "toe (deg, + toe-in)", |p| {
            Some(deg(p.toe))
        }),
        travel_figure(model, curves, "caster", "Caster", "caster (deg, + top rearward)", |p| {
            p.caster.map(deg)
        }),
        travel_figure(
            model,
            curves,
            "kingpin-inclination",
            "Kingpin inclination",
            "kingpin inclination (deg, + top inboard)",
            |p| p.kingpin_inclination.map(deg),
        ),
        travel_figure(model, curves, "track-change", "Track change", "outboard (m)", |p| {
            Some(p.track_change)
        }),
        travel_figure(
            model,
            curves,
            "wheelbase-change",
            "Wheelbase change",
            "x displacement (m)",
            |p| Some(p.wheelbase_change),
        ),
        travel_figure(
            model,
            curves,
            "roll-centre-height",
            "Kinematic roll-centre height",
            "height above the ground (m)",
            |p| p.roll_centre_height,
        ),
    ]
    .into_iter()
    .flatten()
    .collect();
    // Motion ratios: one line per element of each corner.
    let mut ratios = Vec::new();
    for c in curves {
        for (k, name) in c.elements.iter().enumerate() {
            let (colour, dash) = PALETTE[ratios.len() % PALETTE.len()];
            ratios.push(Line {
                label: Some(format!(
                    "{} {}",
                    vehsim_topology::escape(&c.corner),
                    vehsim_topology::escape(name)
                )),
                points: c.points.iter().map(|p| (p.travel, p.motion_ratios[k])).collect(),
                colour,
                dash,
            });
        }
    }
    if !ratios.is_empty() {
        figures.push(Figure {
            file: "motion-ratios".into(),
            title: format!("Spring and damper motion ratios ({})", vehsim_topology::escape(model)),
            x_label: "wheel travel z (m, + bump)".into(),
            y_label: "dl/dz (negative: shortens in bump)".into(),
            scale: Scale::Linear,
            lines: ratios,
            notes: Vec::new(),
        });
    }
    for r in rolls {
        let line = |k: usize, label: String, f: &dyn Fn(&vehsim_suspension::RollPoint) -> f64| {
            let (colour, dash) = PALETTE[k];
            Line {
                label: Some(label),
                points: r.points.iter().map(|p| (deg(p.roll), deg(f(p)))).collect(),
                colour,
                dash,
            }
        };
        let (a, b) = (vehsim_topology::escape(&r.corner), vehsim_topology::escape(&r.opposite));
        figures.push(Figure {
            file: format!("roll-{}", r.corner),
            title: format!(
                "Roll camber and roll steer, {a} and {b} ({})",
                vehsim_topology::escape(model)
            ),
            x_label: "chassis roll (deg, + left side up)".into(),
            y_label: "angle (deg)".into(),
            scale: Scale::Linear,
            lines: vec![
                line(0, format!("camber {a}"), &|p| p.corner.camber),
                line(1, format!("camber {b}"), &|p| p.opposite.camber),
                line(2, format!("toe {a}"), &|p| p.corner.toe),
                line(3, format!("toe {b}"), &|p| p.opposite.toe),
            ],
            notes: Vec::new(),
        });
    }
    write_all(dir, &figures)
}
