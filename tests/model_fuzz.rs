//! Randomly damaged model files — lines deleted, duplicated or swapped,
//! values exchanged, garbage bytes inserted, the file cut short — fed to the
//! reader a user's file goes through: it answers with an error or a valid
//! model, never a panic; an error is one line; and a valid model survives
//! its static equilibrium and a short run of every method without
//! panicking either.

use std::sync::Arc;

use proptest::prelude::*;
use vehsim::{Method, RunOptions, load_model, simulate};
use vehsim_suite::TempDir;

const MODELS: [&str; 2] = [vehsim::PAPER_VEHICLE_TOML, vehsim::TRAILING_ARM_TOML];

/// One way of damaging a file.
#[derive(Debug, Clone)]
enum Damage {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    /// Give line `a`'s value to line `b` (both `key = value`).
    SwapValues(usize, usize),
    InsertBytes(usize, Vec<u8>),
    Truncate(usize),
}

fn damage() -> impl Strategy<Value = Damage> {
    // Line and byte positions, taken modulo the file's length.
    prop_oneof![
        (0..1usize << 16).prop_map(Damage::DeleteLine),
        (0..1usize << 16).prop_map(Damage::DuplicateLine),
        (0..1usize << 16, 0..1usize << 16).prop_map(|(a, b)| Damage::SwapLines(a, b)),
        (0..1usize << 16, 0..1usize << 16).prop_map(|(a, b)| Damage::SwapValues(a, b)),
        (
            0..1usize << 16,
            prop_oneof![
                prop::collection::vec(any::<u8>(), 1..8),
                // Characters that mean something to TOML.
                prop::collection::vec(
                    prop::sample::select(b"[]{}=\",.#'\n-+e0123456789nainf".to_vec()),
                    1..6
                ),
            ]
        )
            .prop_map(|(at, bytes)| Damage::InsertBytes(at, bytes)),
        (0..1usize << 16).prop_map(Damage::Truncate),
    ]
}

fn apply(text: &[u8], damage: &Damage) -> Vec<u8> {
    let mut lines: Vec<Vec<u8>> = text.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
    let n = lines.len();
    match damage {
        Damage::DeleteLine(i) => {
            lines.remove(i % n);
        }
        Damage::DuplicateLine(i) => {
            let line = lines[i % n].clone();
            lines.insert(i % n, line);
        }
        Damage::SwapLines(a, b) => lines.swap(a % n, b % n),
        Damage::SwapValues(a, b) => {
            let value =
                |line: &[u8]| line.iter().position(|&c| c == b'=').map(|k| line[k..].to_vec());
            let (a, b) = (a % n, b % n);
            if let (Some(va), Some(k)) =
                (value(&lines[a]), lines[b].iter().position(|&c| c == b'='))
            {
                lines[b].truncate(k);
                lines[b].extend_from_slice(&va);
            }
        }
        Damage::InsertBytes(at, bytes) => {
            let mut out = text.to_vec();
            let at = at % (text.len() + 1);
            out.splice(at..at, bytes.iter().copied());
            return out;
        }
        Damage::Truncate(at) => return text[..at % (text.len() + 1)].to_vec(),
    }
    lines.join(&b'\n')
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn damaged_model_files_give_an_error_or_a_model_never_a_panic(
        which in 0..MODELS.len(),
        damages in prop::collection::vec(damage(), 1..4),
    ) {
        let mut text = MODELS[which].as_bytes().to_vec();
        for d in &damages {
            text = apply(&text, d);
        }
        let dir = TempDir::new("model-fuzz");
        let path = dir.path().join("damaged.toml");
        std::fs::write(&path, &text).unwrap();
        match load_model(&path) {
            Err(e) => {
                let message = e.to_string();
                prop_assert!(!message.is_empty() && !message.contains('\n'), "{message:?}");
            }
            Ok(model) => {
                prop_assert_eq!(model.coordinates().len(), model.dof());
                prop_assert!(model.run().step > 0.0 && model.run().step <= model.run().end_time);
                // A valid model is usable: a few steps of every method end
                // in a result or an error, not a panic.
                let model = Arc::new(model);
                let mut options = RunOptions::from_model(&model);
                options.end_time = 20.0 * options.step;
                for method in Method::ALL {
                    if let Err(e) = simulate(&model, method, &options) {
                        prop_assert!(!e.to_string().contains('\n'), "{e}");
                    }
                }
            }
        }
    }
}

#[test]
fn the_damage_is_what_it_says() {
    let text = b"a = 1\nb = 2\n[c]";
    assert_eq!(apply(text, &Damage::DeleteLine(1)), b"a = 1\n[c]");
    assert_eq!(apply(text, &Damage::DuplicateLine(0)), b"a = 1\na = 1\nb = 2\n[c]");
    assert_eq!(apply(text, &Damage::SwapLines(0, 2)), b"[c]\nb = 2\na = 1");
    assert_eq!(apply(text, &Damage::SwapValues(0, 1)), b"a = 1\nb = 1\n[c]");
    assert_eq!(apply(text, &Damage::SwapValues(2, 1)), text.to_vec(), "no value on line 2");
    assert_eq!(apply(text, &Damage::InsertBytes(1, vec![0xff])), b"a\xff = 1\nb = 2\n[c]");
    assert_eq!(apply(text, &Damage::Truncate(3)), b"a =");
}
