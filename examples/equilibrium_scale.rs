//! The static equilibrium of vehicles with many wheels
//! (`vehsim::models::multi_axle_vehicle`, the scaling benchmark's combs),
//! timed by size: `cargo run --release --example equilibrium_scale -- 200
//! 400 1000`. Prints the bodies, the Newton iterations, the residual and
//! the wall time of [`Model::static_equilibrium`](vehsim::model::Model)
//! alone (the model is built before the clock starts).

use std::time::Instant;

use vehsim::model::EquilibriumOptions;

fn main() {
    let mut sizes = Vec::new();
    for arg in std::env::args().skip(1) {
        match arg.parse::<usize>() {
            Ok(n) if (2..=vehsim::models::MAX_SUSPENSIONS).contains(&n) => sizes.push(n),
            _ => {
                let most = vehsim::models::MAX_SUSPENSIONS;
                eprintln!("error: not a number of wheels from 2 to {most}: {arg}");
                std::process::exit(2);
            }
        }
    }
    let sizes = if sizes.is_empty() { vec![200, 400, 600, 1000] } else { sizes };
    println!("wheels  bodies  iterations  residual_N  seconds");
    for wheels in sizes {
        let model = vehsim::models::multi_axle_vehicle(wheels);
        let start = Instant::now();
        let result = model.static_equilibrium(model.run().start_x, &EquilibriumOptions::default());
        let seconds = start.elapsed().as_secs_f64();
        match result {
            Ok(eq) => println!(
                "{wheels:>6}  {:>6}  {:>10}  {:>10.2e}  {seconds:.3}",
                model.bodies().len(),
                eq.iterations,
                eq.residual
            ),
            Err(e) => println!("{wheels:>6}  {e} ({seconds:.3} s)"),
        }
    }
}
