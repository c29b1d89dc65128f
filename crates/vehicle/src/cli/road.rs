//! `vehsim road`: the profile of each track as CSV, its fitted ISO 8608
//! class, and its spectrum against the class limits.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;

use super::CliError;
use crate::model_or_default;
use crate::output::write_file_atomically;

#[derive(Debug, Args)]
pub(super) struct RoadArgs {
    /// The model file (default: the embedded paper vehicle).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Write the profile here as CSV (`x` and one height column per
    /// track), appearing only once complete; without it, only the summary
    /// is printed.
    #[arg(long, short, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Write the profile and its PSD against the ISO 8608 classes (PNG and
    /// SVG) into this folder.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

pub(super) fn run(args: RoadArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let model = model_or_default(args.model.as_deref())?;
    #[cfg(not(feature = "plot"))]
    if args.plot.is_some() {
        return Err(CliError::Usage(
            "this vehsim was built without the 'plot' feature: --plot is not available".into(),
        ));
    }
    let sample = model.road_sample();
    let (first, last) = (sample.x[0], sample.x[sample.x.len() - 1]);
    writeln!(
        out,
        "road of {}: {} track{} from {first} m to {last} m every {} m ({} points)",
        vehsim_topology::escape(model.name()),
        sample.tracks.len(),
        if sample.tracks.len() == 1 { "" } else { "s" },
        vehsim_forces::SPACING,
        sample.x.len()
    )?;
    for ((name, z), class) in sample.tracks.iter().zip(sample.classes()) {
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        let rms = (z.iter().map(|h| (h - mean) * (h - mean)).sum::<f64>() / z.len() as f64).sqrt();
        let fit = match class {
            Some((g, Some(c))) => format!("fitted Gd(n0) = {g:.4e} m³: class {}", c.name()),
            Some((g, None)) => format!("fitted Gd(n0) = {g:.4e} m³: no class"),
            None => "too short to fit Gd(n0) (it needs about 225 m)".to_owned(),
        };
        writeln!(out, "  {name}: r.m.s. {rms:.4e} m about its mean; {fit}")?;
    }
    if let Some(path) = &args.out {
        write_file_atomically(path, |w| {
            let names: Vec<&str> = sample.tracks.iter().map(|(n, _)| n.as_str()).collect();
            writeln!(w, "x,{}", names.join(","))?;
            for (k, x) in sample.x.iter().enumerate() {
                write!(w, "{x}")?;
                for (_, z) in &sample.tracks {
                    write!(w, ",{}", z[k])?;
                }
                writeln!(w)?;
            }
            Ok(())
        })?;
        writeln!(out, "wrote {}", path.display())?;
    }
    #[cfg(feature = "plot")]
    if let Some(dir) = &args.plot {
        for f in crate::plot::write_road_figures(dir, model.name(), &sample)? {
            writeln!(out, "wrote {}", f.display())?;
        }
    }
    Ok(())
}
