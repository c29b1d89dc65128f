//! Writes the model file of a chain of `n` links hanging from a fixed
//! basebody (`vehsim::models::hanging_chain_toml`), for the set-up
//! benchmarks of large models (`docs/performance.md`, "Set-up against
//! model size"):
//!
//! ```text
//! cargo run --release --example hanging_chain -- 20000 > chain.toml
//! /usr/bin/time -v target/release/vehsim simulate --model chain.toml --out run.csv
//! ```

fn main() {
    let n = std::env::args().nth(1).and_then(|a| a.parse::<usize>().ok()).filter(|&n| n > 0);
    let Some(n) = n else {
        eprintln!("usage: hanging_chain LINKS (a positive whole number)");
        std::process::exit(2);
    };
    print!("{}", vehsim::models::hanging_chain_toml(n));
}
