//! `vehsim kinematics`: each corner driven through wheel travel with the
//! chassis held, its K&C quantities as a table, JSON or figures.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use vehsim_suspension::{Corner, Kinematics, RollCurve, TravelCurve};

use super::CliError;
use crate::model_or_default;

#[derive(Debug, Args)]
pub(super) struct KinematicsArgs {
    /// The model file (a spatial model with tires).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// One corner, by its tire's name less `tire_` (`fl`) or in full
    /// (default: every corner).
    #[arg(long, value_name = "NAME")]
    corner: Option<String>,
    /// Wheel travel from the design pose, m, + in bump.
    #[arg(
        long,
        value_name = "FROM:TO:STEP",
        default_value = "-0.1:0.1:0.01",
        allow_hyphen_values = true
    )]
    travel: String,
    /// Also roll the chassis by up to DEG degrees either way (opposite
    /// travel on the corner's axle): roll camber and roll steer.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    roll: Option<f64>,
    /// Print JSON instead of tables (angles in rad, lengths in m).
    #[arg(long)]
    json: bool,
    /// Write the curves as PNG and SVG into this directory.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// The travels of `FROM:TO:STEP`, both ends included.
fn travels(text: &str) -> Result<Vec<f64>, String> {
    let bad = |why: &str| format!("--travel '{text}' {why}");
    let parts: Vec<&str> = text.split(':').collect();
    let [from, to, step] = parts.as_slice() else {
        return Err(bad("must be FROM:TO:STEP (metres, e.g. -0.1:0.1:0.005)"));
    };
    let number = |s: &str| s.trim().parse::<f64>().ok().filter(|x| x.is_finite());
    let (Some(from), Some(to), Some(step)) = (number(from), number(to), number(step)) else {
        return Err(bad("must be three finite numbers FROM:TO:STEP"));
    };
    if from > to {
        return Err(bad("must have FROM at most TO"));
    }
    if from.abs().max(to.abs()) > 10.0 {
        return Err(bad("asks for more than 10 m of travel"));
    }
    if step <= 0.0 {
        return Err(bad("must have a positive STEP"));
    }
    let count = ((to - from) / step + 1e-9).floor() + 1.0;
    if count > 100_001.0 {
        return Err(bad("has more than 100 001 points"));
    }
    Ok((0..count as usize).map(|k| from + k as f64 * step).collect())
}

/// The roll angles of `--roll DEG`: 21 from −DEG to DEG, in rad.
fn rolls(deg: f64) -> Result<Vec<f64>, String> {
    if !(deg.is_finite() && deg > 0.0 && deg < 45.0) {
        return Err(format!("--roll {deg} must be a roll angle above 0 and below 45 degrees"));
    }
    Ok((-10..=10).map(|k| (deg * f64::from(k) / 10.0).to_radians()).collect())
}

#[derive(Serialize)]
struct JsonReport<'a> {
    model: &'a str,
    units: &'static str,
    corners: &'a [TravelCurve],
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    roll: &'a [RollCurve],
}

pub(super) fn run(args: KinematicsArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let travels = travels(&args.travel).map_err(CliError::Usage)?;
    let rolls = args.roll.map(rolls).transpose().map_err(CliError::Usage)?;
    let model = model_or_default(args.model.as_deref())?;
    let kc = Kinematics::new(&model).map_err(crate::Error::from)?;
    let corners: Vec<&Corner> = match &args.corner {
        Some(name) => vec![kc.corner(name).map_err(crate::Error::from)?],
        None => kc.corners().iter().collect(),
    };
    let mut curves = Vec::new();
    for c in &corners {
        curves.push(kc.travel(c, &travels).map_err(crate::Error::from)?);
    }
    let mut roll_curves = Vec::new();
    if let Some(rolls) = &rolls {
        for c in &corners {
            roll_curves.push(kc.roll(c, rolls).map_err(crate::Error::from)?);
        }
    }
    let figures = match &args.plot {
        Some(dir) => {
            crate::plot::write_kinematics_figures(dir, model.name(), &curves, &roll_curves)?
        }
        None => Vec::new(),
    };
    if args.json {
        let report = JsonReport {
            model: model.name(),
            units: "angles in rad, lengths in m, motion ratios in m/m (rad/m on a revolute joint)",
            corners: &curves,
            roll: &roll_curves,
        };
        writeln!(out, "{}", serde_json::to_string_pretty(&report).map_err(std::io::Error::other)?)?;
    } else {
        for (c, curve) in corners.iter().zip(&curves) {
            write_curve(c, curve, out)?;
        }
        for r in &roll_curves {
            write_roll(r, out)?;
        }
        for f in &figures {
            writeln!(out, "wrote {}", f.display())?;
        }
    }
    Ok(())
}

/// Degrees, without a negative zero at the table's precision.
fn deg(x: f64) -> f64 {
    let d = x.to_degrees();
    if d.abs() < 5e-5 { 0.0 } else { d }
}

fn optional(x: Option<f64>, f: impl Fn(f64) -> String) -> String {
    x.map_or_else(|| "-".to_owned(), f)
}

fn write_curve(corner: &Corner, curve: &TravelCurve, out: &mut dyn Write) -> std::io::Result<()> {
    let side = corner.side().name();
    writeln!(
        out,
        "corner {} ({side}), the chassis held, {} travel point{}",
        vehsim_topology::escape(corner.name()),
        curve.points.len(),
        if curve.points.len() == 1 { "" } else { "s" }
    )?;
    if !curve.linkage {
        // Constant angles are said only where they are (a semi-trailing
        // arm turns its wheel).
        let spread = |f: fn(&vehsim_suspension::TravelPoint) -> f64| {
            let values = curve.points.iter().map(f);
            values.clone().fold(f64::MIN, f64::max) - values.fold(f64::MAX, f64::min)
        };
        let constant = spread(|p| p.camber) < 1e-12 && spread(|p| p.toe) < 1e-12;
        writeln!(
            out,
            "no control arms or strut: no kingpin axis or roll centre{}",
            if constant { "; the wheel keeps its camber and toe as it travels" } else { "" }
        )?;
    }
    let mut header = format!(
        "{:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>10}",
        "travel", "camber", "toe", "caster", "KPI", "track", "wheelbase"
    );
    for name in &curve.elements {
        header.push_str(&format!(" {:>12}", format!("MR {}", vehsim_topology::escape(name))));
    }
    header.push_str(&format!(" {:>9}", "RC height"));
    writeln!(out, "{header}")?;
    let mut units = format!(
        "{:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>10}",
        "(m)", "(deg)", "(deg)", "(deg)", "(deg)", "(m)", "(m)"
    );
    for _ in &curve.elements {
        units.push_str(&format!(" {:>12}", "(dl/dz)"));
    }
    units.push_str(&format!(" {:>9}", "(m)"));
    writeln!(out, "{units}")?;
    for p in &curve.points {
        let mut line = format!(
            "{:>9.4} {:>9.4} {:>9.4} {:>9} {:>9} {:>10.6} {:>10.6}",
            p.travel + 0.0,
            deg(p.camber),
            deg(p.toe),
            optional(p.caster, |c| format!("{:.4}", deg(c))),
            optional(p.kingpin_inclination, |c| format!("{:.4}", deg(c))),
            p.track_change + 0.0,
            p.wheelbase_change + 0.0,
        );
        for r in &p.motion_ratios {
            line.push_str(&format!(" {:>12.5}", r + 0.0));
        }
        line.push_str(&format!(" {:>9}", optional(p.roll_centre_height, |h| format!("{h:.4}"))));
        writeln!(out, "{line}")?;
    }
    writeln!(out)
}

fn write_roll(r: &RollCurve, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        out,
        "axle of {} and {} rolled (track {:.4} m): roll camber {:.4} deg/deg, roll steer {:.4} \
         deg/deg (corner {}, relative to the chassis, at zero roll)",
        vehsim_topology::escape(&r.corner),
        vehsim_topology::escape(&r.opposite),
        r.track,
        r.roll_camber + 0.0,
        r.roll_steer + 0.0,
        vehsim_topology::escape(&r.corner),
    )?;
    writeln!(
        out,
        "{:>9} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "roll", "travel", "camber", "toe", "travel'", "camber'", "toe'"
    )?;
    writeln!(
        out,
        "{:>9} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "(deg)", "(m)", "(deg)", "(deg)", "(m)", "(deg)", "(deg)"
    )?;
    for p in &r.points {
        writeln!(
            out,
            "{:>9.3} {:>10.5} {:>10.4} {:>10.4} {:>10.5} {:>10.4} {:>10.4}",
            deg(p.roll),
            p.corner.travel + 0.0,
            deg(p.corner.camber),
            deg(p.corner.toe),
            p.opposite.travel + 0.0,
            deg(p.opposite.camber),
            deg(p.opposite.toe),
        )?;
    }
    writeln!(out, "(' : the opposite corner; camber relative to the chassis)")?;
    writeln!(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn travel_ranges_are_parsed_with_both_ends() {
        let t = travels("-0.1:0.1:0.001").unwrap();
        assert_eq!(t.len(), 201);
        assert!((t[200] - 0.1).abs() < 1e-12);
        assert_eq!(travels("0:0:1").unwrap(), vec![0.0]);
        for bad in ["0.1:-0.1:0.01", "a:b:c", "0:1", "0:1:0", "0:1:-1", "0:nan:1", "0:20:1"] {
            assert!(travels(bad).is_err(), "{bad}");
        }
        assert!(rolls(0.0).is_err() && rolls(90.0).is_err() && rolls(3.0).unwrap().len() == 21);
    }
}
