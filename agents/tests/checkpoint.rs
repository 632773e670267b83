//! Checkpoints round-trip exactly; a truncated, foreign or other-algorithm file is refused
//! with the file named; a write leaves no temporary file and a failed one keeps the old file.

use hrigym_agents::run::checkpoint::Checkpoint;
use tch::{Kind, Tensor};

fn sample() -> Checkpoint {
    Checkpoint {
        algo: "phase-ann".into(),
        iteration: 12,
        tensors: vec![
            (
                "w".into(),
                Tensor::randn([3, 4], (Kind::Float, tch::Device::Cpu)),
            ),
            ("d".into(), Tensor::from_slice(&[1.5f64, -2.25])),
            ("n".into(), Tensor::from(7i64)),
        ],
        state: serde_json::json!({"mean": [0.1, 1e-300], "rng": "abc"}),
    }
}

#[test]
fn round_trips_exactly_and_identical_states_give_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.safetensors");
    let c = sample();
    c.save(&p).unwrap();
    let first = std::fs::read(&p).unwrap();
    c.save(&p).unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), first, "same state, same bytes");
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1, "no temporary file left behind");
    let back = Checkpoint::load(&p, "phase-ann").unwrap();
    assert_eq!(back.iteration, 12);
    assert_eq!(back.state, c.state);
    for (n, t) in &c.tensors {
        let b = back.tensor(n).unwrap();
        assert!(b.equal(t), "{n}");
        assert_eq!(b.kind(), t.kind());
    }
}

#[test]
fn bad_files_are_refused_and_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.safetensors");
    sample().save(&p).unwrap();
    let good = std::fs::read(&p).unwrap();
    let err = |bytes: &[u8], algo: &str| {
        let q = dir.path().join("bad.safetensors");
        std::fs::write(&q, bytes).unwrap();
        let e = Checkpoint::load(&q, algo).unwrap_err().to_string();
        assert!(e.contains("bad.safetensors"), "{e}");
        e
    };
    assert!(err(&good[..good.len() - 9], "phase-ann").contains("truncated"));
    assert!(err(b"not a checkpoint at all", "phase-ann").contains("truncated"));
    assert!(err(&good, "ppo").contains("checkpoint of 'phase-ann', not of 'ppo'"));
    // A valid safetensors file without hrigym metadata.
    let q = dir.path().join("plain.safetensors");
    Tensor::write_safetensors(&[("x", Tensor::from(1.0f32))], &q).unwrap();
    let e = Checkpoint::load(&q, "phase-ann").unwrap_err().to_string();
    assert!(e.contains("not an hrigym checkpoint"), "{e}");
    let missing = Checkpoint::load(&dir.path().join("none"), "phase-ann").unwrap_err();
    assert!(missing.to_string().contains("cannot read"));
}

#[test]
fn a_failed_write_keeps_the_previous_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.safetensors");
    let c = sample();
    c.save(&p).unwrap();
    let before = std::fs::read(&p).unwrap();
    let bad = Checkpoint {
        tensors: vec![("b".into(), Tensor::from(true))],
        ..sample()
    };
    let e = bad.save(&p).unwrap_err().to_string();
    assert!(e.contains("Bool"), "{e}");
    assert_eq!(std::fs::read(&p).unwrap(), before);
}

#[test]
fn corrupt_non_finite_oversized_and_special_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.safetensors");
    sample().save(&p).unwrap();
    let good = std::fs::read(&p).unwrap();
    let load = |bytes: &[u8]| {
        let q = dir.path().join("x.safetensors");
        std::fs::write(&q, bytes).unwrap();
        Checkpoint::load(&q, "phase-ann")
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    assert!(load(&good).is_ok());
    // A flipped bit in the last tensor byte (the data follow the header) is caught by its CRC.
    let mut flipped = good.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 0x01;
    let e = load(&flipped).unwrap_err();
    assert!(e.contains("does not match its checksum"), "{e}");
    // NaN weights are refused on load, even with a matching checksum.
    let mut nan = sample();
    nan.tensors[1].1 = Tensor::from_slice(&[f64::NAN, 1.0]);
    let q = dir.path().join("nan.safetensors");
    nan.save(&q).unwrap();
    let e = Checkpoint::load(&q, "phase-ann").unwrap_err().to_string();
    assert!(e.contains("tensor 'd' holds NaN"), "{e}");
    // An absurd iteration.
    let mut far = sample();
    far.iteration = 1_000_000_000_000;
    let q = dir.path().join("far.safetensors");
    far.save(&q).unwrap();
    let e = Checkpoint::load(&q, "phase-ann").unwrap_err().to_string();
    assert!(e.contains("'iteration'"), "{e}");
    // A link to a device is not read at all (it would be read until memory ran out).
    let link = dir.path().join("zero.safetensors");
    std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
    let e = Checkpoint::load(&link, "phase-ann")
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a regular file"), "{e}");
}
