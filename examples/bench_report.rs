//! Turns criterion's results (`target/criterion`) into the markdown tables
//! of `docs/performance.md`: the median of every benchmark, per group, with
//! the log-log slope of each variant against the size and, where a
//! `recursive` variant is present, the sizes at which it is the fastest.
//!
//! `cargo bench` first, then `cargo run --release --example bench_report
//! [GROUP...]` (default: every group found).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `group -> variant -> size -> median seconds`.
type Results = BTreeMap<String, BTreeMap<String, BTreeMap<usize, f64>>>;

/// `group -> benchmark -> median seconds`, for benchmarks without a size.
type Named = BTreeMap<String, Vec<(String, f64)>>;

fn median_seconds(estimates: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(estimates).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(v["median"]["point_estimate"].as_f64()? * 1e-9)
}

fn read(root: &Path) -> (Results, Named) {
    let mut out = Results::new();
    let mut named = Named::new();
    let dirs = |p: &Path| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(p)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.is_dir() && p.file_name().is_some_and(|n| n != "report"))
            .collect();
        v.sort();
        v
    };
    let name = |p: &Path| p.file_name().unwrap().to_string_lossy().into_owned();
    for group in dirs(root) {
        for variant in dirs(&group) {
            if let Some(t) = median_seconds(&variant.join("new/estimates.json")) {
                named.entry(name(&group)).or_default().push((name(&variant), t));
                continue;
            }
            for size in dirs(&variant) {
                let Some(t) = median_seconds(&size.join("new/estimates.json")) else { continue };
                match name(&size).parse::<usize>() {
                    Ok(n) => {
                        out.entry(name(&group))
                            .or_default()
                            .entry(name(&variant))
                            .or_default()
                            .insert(n, t);
                    }
                    Err(_) => named
                        .entry(name(&group))
                        .or_default()
                        .push((format!("{}/{}", name(&variant), name(&size)), t)),
                }
            }
        }
    }
    (out, named)
}

/// Least-squares slope of `ln t` against `ln n`.
fn slope(points: &[(usize, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let xs: Vec<f64> = points.iter().map(|(n, _)| (*n as f64).ln()).collect();
    let ys: Vec<f64> = points.iter().map(|(_, t)| t.ln()).collect();
    let (mx, my) =
        (xs.iter().sum::<f64>() / xs.len() as f64, ys.iter().sum::<f64>() / ys.len() as f64);
    let num: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let den: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    Some(num / den)
}

fn format_time(t: f64) -> String {
    if t < 1e-6 {
        format!("{:.0} ns", t * 1e9)
    } else if t < 1e-3 {
        format!("{:.2} µs", t * 1e6)
    } else {
        format!("{:.2} ms", t * 1e3)
    }
}

fn main() {
    let root = Path::new("target/criterion");
    let (results, named) = read(root);
    let wanted: Vec<String> = std::env::args().skip(1).collect();
    for (group, benches) in &named {
        if !wanted.is_empty() && !wanted.contains(group) {
            continue;
        }
        let fastest = benches.iter().map(|(_, t)| *t).fold(f64::INFINITY, f64::min);
        println!("### {group}\n");
        println!("| benchmark | median | ratio to the fastest |");
        println!("|---|---:|---:|");
        let mut sorted = benches.clone();
        sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
        for (name, t) in sorted {
            println!("| {name} | {} | {:.2} |", format_time(t), t / fastest);
        }
        println!();
    }
    if results.is_empty() && named.is_empty() {
        eprintln!(
            "bench_report: no criterion results under {}: run `cargo bench` first",
            root.display()
        );
        std::process::exit(1);
    }
    for (group, variants) in &results {
        if !wanted.is_empty() && !wanted.contains(group) {
            continue;
        }
        let names: Vec<&String> = variants.keys().collect();
        let sizes: Vec<usize> = {
            let mut s: Vec<usize> = variants.values().flat_map(|m| m.keys().copied()).collect();
            s.sort_unstable();
            s.dedup();
            s
        };
        println!("### {group}\n");
        println!("| n | {} |", names.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(" | "));
        println!("|---:|{}", "---:|".repeat(names.len()));
        for n in &sizes {
            let cells: Vec<String> = names
                .iter()
                .map(|v| variants[*v].get(n).map_or("-".into(), |t| format_time(*t)))
                .collect();
            println!("| {n} | {} |", cells.join(" | "));
        }
        println!();
        for v in &names {
            let points: Vec<(usize, f64)> = variants[*v].iter().map(|(n, t)| (*n, *t)).collect();
            let upper = &points[points.len() / 2..];
            if let (Some(all), Some(high)) = (slope(&points), slope(upper)) {
                println!(
                    "- `{v}`: log-log slope {all:.2} over n = {}..{}, {high:.2} over n = {}..{}",
                    points[0].0,
                    points[points.len() - 1].0,
                    upper[0].0,
                    upper[upper.len() - 1].0
                );
            }
        }
        if let Some(rec) = variants.get("recursive") {
            for (v, other) in variants.iter().filter(|(v, _)| v.as_str() != "recursive") {
                let wins: Vec<usize> = sizes
                    .iter()
                    .copied()
                    .filter(|n| matches!((rec.get(n), other.get(n)), (Some(a), Some(b)) if a < b))
                    .collect();
                let first_win = sizes.iter().find(|n| {
                    sizes
                        .iter()
                        .filter(|m| *m >= *n)
                        // Sizes only one of the two was measured at do not count.
                        .all(|m| wins.contains(m) || !rec.contains_key(m) || !other.contains_key(m))
                });
                match first_win {
                    Some(n) if *n == sizes[0] => {
                        println!("- recursive is faster than `{v}` at every n measured")
                    }
                    Some(n) => println!("- recursive is faster than `{v}` from n = {n} on"),
                    None => {
                        println!("- recursive is not faster than `{v}` at the largest n measured")
                    }
                }
            }
        }
        println!();
    }
}
