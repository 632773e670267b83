//! An encoder that fails is an error that passes ffmpeg's words on and leaves nothing: a stand-in
//! `ffmpeg` first on PATH (this test binary's only test, since it changes the process's PATH)
//! prints an error and exits 1.

use std::os::unix::fs::PermissionsExt;

use hrigym_sim::video::VideoWriter;

#[test]
fn a_failing_ffmpeg_is_an_error_with_its_words_and_no_file() {
    let bin = tempfile::tempdir().unwrap();
    let fake = bin.path().join("ffmpeg");
    std::fs::write(
        &fake,
        "#!/bin/sh\ncat >/dev/null\necho 'Conversion failed: out of cheese' >&2\nexit 1\n",
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!(
        "{}:{}",
        bin.path().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    // SAFETY: this test binary has this one test, so no other thread reads the environment.
    unsafe { std::env::set_var("PATH", path) };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("clip.mp4");
    let (w, h) = (16u32, 16u32);
    let result = VideoWriter::create(&out, w, h, 10).and_then(|mut v| {
        // The stand-in may exit before or after reading the frame: either way an error.
        let pushed = v.push(&vec![128u8; (w * h * 3) as usize]);
        pushed.and_then(|_| v.finish())
    });
    let e = result.unwrap_err().to_string();
    assert!(e.contains("clip.mp4"), "{e}");
    assert!(
        e.contains("out of cheese") || e.contains("stopped accepting frames"),
        "ffmpeg's words are passed on: {e}"
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "a failed encode leaves nothing"
    );
}
