//! `vehsim compare`: the paper's study on this machine — Table 1 and
//! Figs. 9-12.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use serde::Serialize;

use super::CliError;
use super::options::{FormulationArgs, RunArgs};
use crate::compare::{Compared, Comparison, Deviation, compare, paper_time};
use crate::{Method, model_or_default};

#[derive(Debug, Args)]
pub(super) struct CompareArgs {
    /// The model file (default: the embedded paper vehicle).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Write Figs. 9-12 (PNG and SVG) into this folder.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Print the results as JSON instead of tables.
    #[arg(long)]
    json: bool,
    /// Timed runs per method, after one warm-up run.
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=1000))]
    repeat: u64,
    #[command(flatten)]
    run: RunArgs,
    #[command(flatten)]
    formulation: FormulationArgs,
}

#[derive(Serialize)]
struct JsonSkipped {
    name: &'static str,
    reason: String,
}

#[derive(Serialize)]
struct JsonComparison {
    model: String,
    steps: usize,
    step_s: f64,
    evaluations_per_run: usize,
    methods: Vec<serde_json::Value>,
    skipped: Vec<JsonSkipped>,
    agree: bool,
    figures: Vec<String>,
}

pub(super) fn run(
    args: CompareArgs,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), CliError> {
    let model = Arc::new(model_or_default(args.model.as_deref())?);
    let options = args.run.options(&model, &args.formulation)?;
    #[cfg(not(feature = "plot"))]
    if args.plot.is_some() {
        return Err(CliError::Usage(
            "this vehsim was built without the 'plot' feature: --plot is not available".into(),
        ));
    }

    let bar = super::progress_bar(
        (Method::ALL.len() as u64) * (args.repeat + 1),
        "{spinner} {msg:<20} [{bar:30}] {pos}/{len} runs",
    );
    let comparison = compare(&model, &options, args.repeat as usize, |method, done, _| {
        bar.set_message(method.name());
        bar.set_position(done as u64);
    })
    .map_err(crate::Error::from)?;
    bar.finish_and_clear();

    let figures = match &args.plot {
        #[cfg(feature = "plot")]
        Some(dir) => crate::plot::write_figures(dir, &model, &comparison)?,
        _ => Vec::new(),
    };
    let agreement = comparison.check();
    if args.json {
        writeln!(out, "{}", json(&comparison, &figures, agreement.is_ok()))?;
    } else {
        write_tables(&comparison, out)?;
        for f in &figures {
            writeln!(out, "wrote {}", f.display())?;
        }
    }
    let _ = err;
    agreement.map_err(|d| CliError::Failure(d.to_string()))
}

fn speedup(cyber_s: f64, median_ms: f64) -> f64 {
    cyber_s * 1e3 / median_ms
}

fn json(c: &Comparison, figures: &[PathBuf], agree: bool) -> String {
    let reference = c.reference().median_ms();
    let paper_ref = paper_time(Method::Recursive);
    let doc = JsonComparison {
        model: c.model.clone(),
        steps: c.options.steps(),
        step_s: c.options.step,
        evaluations_per_run: c.reference().trajectory.evaluations,
        methods: c
            .runs
            .iter()
            .map(|r| {
                let p = paper_time(r.method);
                let columns = Deviation::columns(r.deviation.compared);
                let mut m = serde_json::Map::new();
                m.insert("name".into(), r.method.name().into());
                m.insert("median_ms".into(), r.median_ms().into());
                m.insert("min_ms".into(), r.min_ms().into());
                m.insert("max_ms".into(), r.max_ms().into());
                m.insert("repeats".into(), r.times.len().into());
                m.insert("ratio_to_recursive".into(), (r.median_ms() / reference).into());
                for (column, value) in columns.iter().zip(r.deviation.values) {
                    m.insert(format!("max_dev_{column}"), value.into());
                }
                m.insert(format!("tolerance_{}", columns[0]), r.tolerance.values[0].into());
                if let Some(miss) = &r.reference {
                    // Against the model file's published reference.
                    m.insert("max_dev_reference".into(), miss.deviation.into());
                    m.insert("reference_column".into(), miss.column.clone().into());
                }
                if let Some(d) = &r.discretization {
                    // Its own error at this step, against its run at half the step.
                    for (column, value) in columns.iter().zip(d.values) {
                        m.insert(format!("discretization_{column}"), value.into());
                    }
                }
                m.insert("paper_pc_at_s".into(), p.pc_at.into());
                m.insert("paper_cyber_s".into(), p.cyber.into());
                m.insert(
                    "paper_ratio_to_recursive_pc_at".into(),
                    (p.pc_at / paper_ref.pc_at).into(),
                );
                m.insert(
                    "paper_ratio_to_recursive_cyber".into(),
                    (p.cyber / paper_ref.cyber).into(),
                );
                m.insert("speedup_over_cyber".into(), speedup(p.cyber, r.median_ms()).into());
                serde_json::Value::Object(m)
            })
            .collect(),
        skipped: c
            .skipped
            .iter()
            .map(|(m, reason)| JsonSkipped { name: m.name(), reason: reason.clone() })
            .collect(),
        agree,
        figures: figures.iter().map(|f| f.display().to_string()).collect(),
    };
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}

fn write_tables(c: &Comparison, out: &mut dyn Write) -> std::io::Result<()> {
    let reference = c.reference();
    let (rec_ms, paper_ref) = (reference.median_ms(), paper_time(Method::Recursive));
    writeln!(
        out,
        "{}: {} RK4 steps of {} s ({} evaluations per run); {} timed runs per method after a warm-up",
        vehsim_topology::escape(&c.model),
        c.options.steps(),
        c.options.step,
        reference.trajectory.evaluations,
        reference.times.len()
    )?;
    writeln!(out)?;
    writeln!(
        out,
        "Simulation time (the paper's Table 1 beside this machine's; ratios to the recursive formula)"
    )?;
    writeln!(out)?;
    writeln!(
        out,
        "{:<20} {:>10} {:>17} {:>6}   {:>11} {:>6}   {:>12} {:>6}   {:>14}",
        "method",
        "here (ms)",
        "[min, max]",
        "ratio",
        "PC/AT (s)",
        "ratio",
        "Cyber (s)",
        "ratio",
        "x Cyber 180/830"
    )?;
    for r in &c.runs {
        let p = paper_time(r.method);
        writeln!(
            out,
            "{:<20} {:>10.2} {:>17} {:>6.2}   {:>11.2} {:>6.2}   {:>12.3} {:>6.2}   {:>14.0}",
            r.method.name(),
            r.median_ms(),
            format!("[{:.2}, {:.2}]", r.min_ms(), r.max_ms()),
            r.median_ms() / rec_ms,
            p.pc_at,
            p.pc_at / paper_ref.pc_at,
            p.cyber,
            p.cyber / paper_ref.cyber,
            speedup(p.cyber, r.median_ms()),
        )?;
    }
    for (m, reason) in &c.skipped {
        writeln!(out, "{:<20} not run: {reason}", m.name())?;
    }
    writeln!(out)?;
    writeln!(out, "Agreement with the recursive formula (largest deviation over the run)")?;
    writeln!(out)?;
    let space = reference.deviation.compared;
    let [a, b, d] = Deviation::columns(space);
    let [ua, ub, ud] = Deviation::units(space);
    writeln!(
        out,
        "{:<20} {:>12} {:>15} {:>17} {:>12}",
        "method",
        format!("{a} ({ua})"),
        format!("{b} ({ub})"),
        format!("{d} ({ud})"),
        format!("allowed {a}")
    )?;
    for r in &c.runs {
        let verdict = if r.deviation.within(&r.tolerance) { "ok" } else { "EXCEEDED" };
        let [x, y, z] = r.deviation.values;
        writeln!(
            out,
            "{:<20} {:>12.2e} {:>15.2e} {:>17.2e} {:>9.0e} {verdict}",
            r.method.name(),
            x,
            y,
            z,
            r.tolerance.values[0]
        )?;
    }
    let measured: Vec<&vehsim_study::MethodRun> =
        c.runs.iter().filter(|r| r.discretization.is_some()).collect();
    if !measured.is_empty() {
        writeln!(
            out,
            "\nBeyond the fixed allowance, each method's own discretization error at this step \
             (its run's difference from its run at half the step); a method is allowed {} times \
             its own and {}'s together:",
            vehsim_study::DISCRETIZATION_FACTOR,
            reference.method.name()
        )?;
        for r in measured {
            if let Some(error) = &r.discretization {
                writeln!(out, "{:<20} {error}", r.method.name())?;
            }
        }
    }
    if space == Compared::Mechanism {
        write_violations(c, out)?;
    }
    write_reference(c, out)
}

/// Each method against the model file's published reference, if it gives
/// one: the largest deviation over its columns at its time.
fn write_reference(c: &Comparison, out: &mut dyn Write) -> std::io::Result<()> {
    let Some(first) = c.runs.iter().find_map(|r| r.reference.as_ref()) else {
        return Ok(());
    };
    writeln!(out)?;
    writeln!(
        out,
        "Agreement with the published reference at t = {} s ({})",
        first.time,
        vehsim_topology::escape(&first.source)
    )?;
    writeln!(out)?;
    writeln!(out, "{:<20} {:>12} {:<16} {:>9}", "method", "largest |Δ|", "in", "allowed")?;
    for r in &c.runs {
        if let Some(m) = &r.reference {
            let verdict = if m.within() { "ok" } else { "EXCEEDED" };
            writeln!(
                out,
                "{:<20} {:>12.2e} {:<16} {:>9.0e} {verdict}",
                r.method.name(),
                m.deviation,
                m.column,
                m.tolerance
            )?;
        }
    }
    Ok(())
}

/// A mechanism's constraint violation by method: the largest `|Φ|` and
/// `|Φ_q q̇|` over the run (each method's `constraint_violation` columns).
fn write_violations(c: &Comparison, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(out)?;
    writeln!(out, "Constraint violation (largest over the run)")?;
    writeln!(out)?;
    writeln!(out, "{:<20} {:>12} {:>15}", "method", "|Φ| (m)", "|Φ_q q̇| (m/s)")?;
    for r in &c.runs {
        let largest = |name: &str| {
            r.trajectory.column(name).map(|v| v.iter().fold(0.0f64, |m, x| m.max(x.abs())))
        };
        match (largest("constraint_violation"), largest("constraint_velocity_violation")) {
            (Some(p), Some(v)) => {
                writeln!(out, "{:<20} {:>12.2e} {:>15.2e}", r.method.name(), p, v)?;
            }
            _ => writeln!(out, "{:<20} {:>12} {:>15}", r.method.name(), "-", "-")?,
        }
    }
    Ok(())
}
