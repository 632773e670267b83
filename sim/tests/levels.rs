//! Difficulty levels: `easy` datasets are byte-identical to those made before levels existed,
//! and each source of difficulty of the `study` level shows its statistic in generated data.

use std::path::Path;

use hrigym_sim::human::dataset::{DatasetConfig, DatasetKind, generate};

/// CRC-32 of every file under `dir` but `config.toml` (which lists the new fields), in path order.
fn digest(dir: &Path) -> u32 {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().unwrap() != "config.toml" {
                files.push(p);
            }
        }
    }
    files.sort();
    let mut h = crc32fast::Hasher::new();
    for f in files {
        h.update(f.strip_prefix(dir).unwrap().to_string_lossy().as_bytes());
        h.update(&std::fs::read(&f).unwrap());
    }
    h.finalize()
}

fn small(kind: DatasetKind) -> DatasetConfig {
    DatasetConfig {
        kind,
        participants: 2,
        per_goal: 1,
        seed: 11,
        ..DatasetConfig::default()
    }
}

#[test]
fn easy_datasets_are_byte_identical_to_those_before_levels() {
    let tmp = tempfile::tempdir().unwrap();
    let mut got = Vec::new();
    for kind in [DatasetKind::Grasp, DatasetKind::Walk, DatasetKind::Handover] {
        let out = tmp.path().join(format!("{kind:?}"));
        generate(&small(kind), &out).unwrap();
        got.push(digest(&out));
    }
    // Digests of the same datasets made by commit 48f1a86, before levels existed.
    assert_eq!(got, vec![0x37ee08a7, 0x66fbec5e, 0xc1a8e41c]);
}
