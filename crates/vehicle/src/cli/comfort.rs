//! `vehsim comfort`: the ISO 2631-1 metrics of a recorded signal (a
//! measured accelerometer channel, another tool's output, a column of
//! `vehsim simulate`).

use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use serde::Serialize;
use vehsim_signal::{Metrics, Weighting, sample_step};

use super::CliError;
use super::options::duration;
use super::ride::{metrics_heading, metrics_row};
use crate::Error;
use crate::ride::SETTLE;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(super) enum WeightingArg {
    /// Vertical (z), m/s².
    Wk,
    /// Horizontal (x, y), m/s².
    Wd,
    /// Rotational (roll, pitch, yaw), rad/s².
    We,
}

impl From<WeightingArg> for Weighting {
    fn from(w: WeightingArg) -> Self {
        match w {
            WeightingArg::Wk => Weighting::Wk,
            WeightingArg::Wd => Weighting::Wd,
            WeightingArg::We => Weighting::We,
        }
    }
}

#[derive(Debug, Args)]
pub(super) struct ComfortArgs {
    /// A CSV file with a header row: a `t` column (s, uniformly sampled)
    /// and the signal (m/s² or rad/s²); '-' reads standard input.
    file: PathBuf,
    /// The signal's column (default: the one column besides `t`).
    #[arg(long, value_name = "NAME")]
    column: Option<String>,
    /// The ISO 2631-1 frequency weighting.
    #[arg(long, value_enum, default_value = "wk")]
    weighting: WeightingArg,
    /// The evaluation window's start, s after the first sample.
    #[arg(long, value_name = "S", default_value_t = SETTLE, allow_negative_numbers = true)]
    settle: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// The `t` column and one other of a CSV record.
struct Record {
    column: String,
    t: Vec<f64>,
    signal: Vec<f64>,
}

/// Reads the `t` column and `column` (or the only other one) of a CSV
/// record; every mistake named with its line.
fn read(reader: impl BufRead, column: Option<&str>) -> Result<Record, String> {
    let mut lines = reader.lines().enumerate();
    let header = loop {
        match lines.next() {
            Some((_, Ok(line))) if line.trim().is_empty() || line.starts_with('#') => continue,
            Some((_, Ok(line))) => break line,
            Some((k, Err(e))) => return Err(format!("line {}: {e}", k + 1)),
            None => return Err("the file is empty: it needs a header row and samples".into()),
        }
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let quote = |names: &[&str]| {
        names
            .iter()
            .map(|n| format!("'{}'", vehsim_topology::escape(n)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let t_index = names.iter().position(|n| *n == "t").ok_or_else(|| {
        format!(
            "the header has no 't' column (the sample times, s); its columns are {}",
            quote(&names)
        )
    })?;
    let others: Vec<&str> = names.iter().copied().filter(|n| *n != "t").collect();
    let wanted = match column {
        Some(c) => c,
        None => match others.as_slice() {
            [only] => only,
            [] => return Err("the file has only a 't' column: there is no signal".into()),
            _ => {
                return Err(format!(
                    "the file has {} signal columns ({}): choose one with --column",
                    others.len(),
                    quote(&others)
                ));
            }
        },
    };
    let index =
        names.iter().position(|n| *n == wanted).filter(|&k| k != t_index).ok_or_else(|| {
            format!(
                "no column '{}' in the header; its signal columns are {}",
                vehsim_topology::escape(wanted),
                quote(&others)
            )
        })?;
    let (mut t, mut signal) = (Vec::new(), Vec::new());
    for (k, line) in lines {
        let line = line.map_err(|e| format!("line {}: {e}", k + 1))?;
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(format!(
                "line {}: {} fields where the header has {}",
                k + 1,
                fields.len(),
                names.len()
            ));
        }
        let number = |i: usize| {
            fields[i].parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                format!(
                    "line {}: column '{}' is '{}', not a finite number",
                    k + 1,
                    vehsim_topology::escape(names[i]),
                    vehsim_topology::escape(fields[i])
                )
            })
        };
        t.push(number(t_index)?);
        signal.push(number(index)?);
    }
    Ok(Record { column: wanted.to_owned(), t, signal })
}

#[derive(Serialize)]
struct JsonComfort<'a> {
    file: String,
    column: &'a str,
    weighting: &'static str,
    step: f64,
    settle: f64,
    axes: serde_json::Map<String, serde_json::Value>,
}

pub(super) fn run(args: ComfortArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let settle = duration("--settle", args.settle)?;
    let path = &args.file;
    let fail = |message: String| CliError::Failure(format!("{}: {message}", path.display()));
    let record = if path.as_os_str() == "-" {
        read(std::io::stdin().lock(), args.column.as_deref())
    } else {
        let file = std::fs::File::open(path)
            .map_err(|source| Error::Read { path: path.clone(), source })?;
        read(BufReader::new(file), args.column.as_deref())
    }
    .map_err(fail)?;
    let weighting: Weighting = args.weighting.into();
    let metrics = Metrics::of_record(&record.t, &record.signal, weighting, settle)
        .map_err(|e| fail(e.to_string()))?;
    let step = sample_step(&record.t).map_err(|e| fail(e.to_string()))?;
    let unit = match weighting {
        Weighting::We => "rad/s²",
        _ => "m/s²",
    };
    if args.json {
        let mut axes = serde_json::Map::new();
        axes.insert(
            record.column.clone(),
            serde_json::to_value(&metrics).map_err(std::io::Error::other)?,
        );
        let doc = JsonComfort {
            file: path.display().to_string(),
            column: &record.column,
            weighting: weighting.name(),
            step,
            settle,
            axes,
        };
        writeln!(out, "{}", serde_json::to_string_pretty(&doc).map_err(std::io::Error::other)?)?;
        return Ok(());
    }
    writeln!(
        out,
        "{}: column '{}', {} samples every {step} s, weighed from {settle} s after the first ({} samples; VDV in unit·s^0.75)",
        path.display(),
        vehsim_topology::escape(&record.column),
        record.t.len(),
        metrics.samples
    )?;
    let name = vehsim_topology::escape(&record.column);
    let width = name.chars().count().max(6);
    metrics_heading(out, "column", width)?;
    metrics_row(out, &name, width, weighting.name(), unit, &metrics)?;
    Ok(())
}
