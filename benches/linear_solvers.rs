//! Which dense solver is faster at which size, measured in one run: the
//! short in-place loops of `vehsim-linalg`, nalgebra's `DMatrix` Cholesky
//! and LU, and faer's blocked low-level factorizations (sequential, as
//! `shared/rust-deps.md` advises on 2 cores).
//!
//! `cargo bench --bench linear_solvers`; results in `docs/performance.md`.
//! Every variant copies the same matrix into its workspace, factors it and
//! solves one right-hand side, allocating nothing inside the loop.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::{MatMut, Par};
use nalgebra::{DMatrix, DVector};

/// `n × n` symmetric positive definite, column-major: `BᵀB + n I`.
fn spd(n: usize) -> Vec<f64> {
    let b: Vec<f64> = (0..n * n).map(|k| ((k * 7919 % 104_729) as f64 / 104_729.0) - 0.5).collect();
    let mut a = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            a[j * n + i] = (0..n).map(|k| b[k * n + i] * b[k * n + j]).sum::<f64>()
                + if i == j { n as f64 } else { 0.0 };
        }
    }
    a
}

const SIZES: [usize; 7] = [5, 13, 35, 67, 100, 131, 259];

fn cholesky(c: &mut Criterion) {
    let mut group = c.benchmark_group("spd_solve");
    for n in SIZES {
        let a = spd(n);
        let rhs: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();

        let mut work = a.clone();
        let mut x = rhs.clone();
        group.bench_with_input(BenchmarkId::new("vehsim-loops", n), &n, |bench, &n| {
            bench.iter(|| {
                work.copy_from_slice(&a);
                x.copy_from_slice(&rhs);
                vehsim_linalg::cholesky_in_place(&mut work, n).unwrap();
                vehsim_linalg::cholesky_solve(&work, n, &mut x);
                black_box(&x);
            })
        });

        let source = DMatrix::from_column_slice(n, n, &a);
        let mut matrix = source.clone();
        let mut v = DVector::from_column_slice(&rhs);
        group.bench_with_input(BenchmarkId::new("nalgebra", n), &n, |bench, _| {
            bench.iter(|| {
                matrix.copy_from(&source);
                v.copy_from_slice(&rhs);
                let factor =
                    std::mem::replace(&mut matrix, DMatrix::zeros(0, 0)).cholesky().unwrap();
                factor.solve_mut(&mut v);
                matrix = factor.unpack_dirty();
                black_box(&v);
            })
        });

        let mut buffer =
            MemBuffer::new(faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<f64>(
                n,
                Par::Seq,
                Default::default(),
            ));
        group.bench_with_input(BenchmarkId::new("faer", n), &n, |bench, &n| {
            bench.iter(|| {
                work.copy_from_slice(&a);
                x.copy_from_slice(&rhs);
                let stack = MemStack::new(&mut buffer);
                let mut m = MatMut::from_column_major_slice_mut(&mut work, n, n);
                faer::linalg::cholesky::llt::factor::cholesky_in_place(
                    m.as_mut(),
                    Default::default(),
                    Par::Seq,
                    stack,
                    Default::default(),
                )
                .unwrap();
                let r = MatMut::from_column_major_slice_mut(&mut x, n, 1);
                faer::linalg::cholesky::llt::solve::solve_in_place(m.as_ref(), r, Par::Seq, stack);
                black_box(&x);
            })
        });

        let mut solver = vehsim_linalg::SpdSolver::new(n);
        group.bench_with_input(BenchmarkId::new("SpdSolver", n), &n, |bench, _| {
            bench.iter(|| {
                work.copy_from_slice(&a);
                x.copy_from_slice(&rhs);
                solver.solve_in_place(&mut work, &mut x).unwrap();
                black_box(&x);
            })
        });
    }
    group.finish();
}

fn lu(c: &mut Criterion) {
    let mut group = c.benchmark_group("lu_solve");
    for n in [13, 35, 67, 100, 131, 259] {
        // An indefinite matrix like the augmented one of Eq. (2).
        let mut a = spd(n);
        for i in 0..n / 3 {
            a[i * n + i] = 0.0;
        }
        let rhs: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let (mut work, mut x, mut pivots) = (a.clone(), rhs.clone(), vec![0; n]);
        group.bench_with_input(BenchmarkId::new("vehsim-loops", n), &n, |bench, &n| {
            bench.iter(|| {
                work.copy_from_slice(&a);
                x.copy_from_slice(&rhs);
                vehsim_linalg::lu_in_place(&mut work, n, &mut pivots).unwrap();
                vehsim_linalg::lu_solve(&work, n, &pivots, &mut x);
                black_box(&x);
            })
        });
        let mut solver = vehsim_linalg::LuSolver::new(n);
        group.bench_with_input(BenchmarkId::new("LuSolver", n), &n, |bench, _| {
            bench.iter(|| {
                work.copy_from_slice(&a);
                x.copy_from_slice(&rhs);
                solver.solve_in_place(&mut work, &mut x).unwrap();
                black_box(&x);
            })
        });
        let source = DMatrix::from_column_slice(n, n, &a);
        let v = DVector::from_column_slice(&rhs);
        group.bench_with_input(BenchmarkId::new("nalgebra-allocating", n), &n, |bench, _| {
            bench.iter(|| black_box(source.clone().lu().solve(&v)))
        });
    }
    group.finish();
}

criterion_group!(benches, cholesky, lu);
criterion_main!(benches);
