//! Helpers shared by the end-to-end tests.

use std::process::{Command, Output};

/// Runs the `hrigym` binary from the repository root.
#[allow(dead_code)]
pub fn hrigym(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hrigym"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("the hrigym binary runs")
}

/// `hrigym data generate --kind KIND --participants P --per-goal K --out DIR`, which must succeed.
#[allow(dead_code)]
pub fn generate(kind: &str, participants: usize, per_goal: usize, out: &std::path::Path) {
    let o = hrigym(&[
        "data",
        "generate",
        "--kind",
        kind,
        "--participants",
        &participants.to_string(),
        "--per-goal",
        &per_goal.to_string(),
        "--out",
        out.to_str().expect("a UTF-8 path"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `hrigym data generate --kind telemanip --operators 3 --episodes 2 --seed SEED --out DIR`,
/// which must succeed; returns its stdout.
#[allow(dead_code)]
pub fn generate_telemanip(seed: u64, out: &std::path::Path) -> String {
    ok(&hrigym(&[
        "data",
        "generate",
        "--kind",
        "telemanip",
        "--operators",
        "3",
        "--episodes",
        "2",
        "--seed",
        &seed.to_string(),
        "--out",
        out.to_str().expect("a UTF-8 path"),
    ]))
}

/// The stdout of a command that must succeed (its stderr in the failure message).
#[allow(dead_code)]
pub fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A command that must fail with every one of `needles` in its stderr, and no panic.
#[allow(dead_code)]
pub fn fails(out: &Output, needles: &[&str]) {
    assert!(!out.status.success(), "expected a failure");
    let err = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert!(err.contains(n), "'{n}' not in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

/// A path as the `&str` a command line takes.
#[allow(dead_code)]
pub fn s(p: &std::path::Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

/// Codec, decoded frame count and `WxH` size of a video's first stream (ffprobe).
#[allow(dead_code)]
pub fn probe_video(path: &std::path::Path) -> (String, u64, String) {
    let out = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=codec_name,nb_read_frames,width,height",
            "-of",
            "csv=p=0",
        ])
        .arg(path)
        .output()
        .expect("ffprobe runs (scripts/setup.sh installs ffmpeg)");
    assert!(
        out.status.success(),
        "ffprobe failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let fields: Vec<&str> = text.trim().split(',').collect();
    (
        fields[0].to_string(),
        fields[3].parse().unwrap(),
        format!("{}x{}", fields[1], fields[2]),
    )
}
