//! H.264 MP4 (or, for an output ending in `.gif`, looped GIF with a palette computed from the
//! clip itself) writing through Debian's `ffmpeg` (installed by `scripts/setup.sh`), and
//! single PNG images ([`write_png`]).
//!
//! Contract: [`VideoWriter::create`] checks that the output folder is writable before any frame is
//! produced; frames go to a temporary file beside the output, which [`VideoWriter::finish`] renames
//! into place only when ffmpeg succeeded and ffprobe reads back every frame, so no half-written
//! or unplayable video is ever left at the output path (the temporary file is a registered
//! [`crate::partial`]: removed on Ctrl-C, swept after a kill).
//! Hand-writing an encoder is not worth it: ffmpeg's libx264 is the field's tool for this.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use crate::error::{SimError, SimResult};

/// Streams RGB frames into an MP4 file.
#[derive(Debug)]
pub struct VideoWriter {
    out: PathBuf,
    tmp: PathBuf,
    child: Option<Child>,
    stdin: Option<ChildStdin>,
    frame_bytes: usize,
    frames: usize,
}

fn video_err(path: &Path, message: impl Into<String>) -> SimError {
    SimError::Video {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Checks that a file can be created at `out` (its folder exists and is writable).
pub fn check_writable(out: &Path) -> SimResult<()> {
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(video_err(
            out,
            format!("folder '{}' does not exist", dir.display()),
        ));
    }
    let probe = dir.join(format!(".hrigym-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| {
        video_err(
            out,
            format!("folder '{}' is not writable: {e}", dir.display()),
        )
    })?;
    let _ = std::fs::remove_file(&probe);
    if out.is_dir() {
        return Err(video_err(out, "the output path is a folder"));
    }
    Ok(())
}

/// Whether `out` names a GIF (by its extension, any case).
fn is_gif(out: &Path) -> bool {
    out.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gif"))
}

impl VideoWriter {
    /// Starts an encoder for `width x height` frames at `fps` (H.264 MP4, or a looped GIF
    /// where `out` ends in `.gif`).
    pub fn create(out: impl AsRef<Path>, width: u32, height: u32, fps: u32) -> SimResult<Self> {
        let out = out.as_ref().to_path_buf();
        check_writable(&out)?;
        let gif = is_gif(&out);
        if !gif && (!width.is_multiple_of(2) || !height.is_multiple_of(2)) {
            return Err(video_err(
                &out,
                format!("H.264 needs even sizes, got {width}x{height}"),
            ));
        }
        if fps == 0 {
            return Err(video_err(&out, "fps must be positive"));
        }
        crate::partial::sweep_stale(&out);
        let tmp = crate::partial::partial_path(&out, if gif { ".gif" } else { ".mp4" });
        // GIF: one palette for the whole clip (palettegen sees every frame), looped forever.
        let codec: &[&str] = if gif {
            &[
                "-filter_complex",
                "split[a][b];[a]palettegen[p];[b][p]paletteuse",
                "-loop",
                "0",
            ]
        } else {
            &[
                "-c:v",
                "libx264",
                "-preset",
                "veryfast",
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
            ]
        };
        let mut child = Command::new("ffmpeg")
            .args([
                "-hide_banner",
                "-loglevel",
                "error",
                "-y",
                "-f",
                "rawvideo",
                "-pix_fmt",
                "rgb24",
            ])
            .args([
                "-s",
                &format!("{width}x{height}"),
                "-r",
                &fps.to_string(),
                "-i",
                "-",
            ])
            .args(codec)
            .arg(&tmp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| {
                video_err(
                    &out,
                    format!("cannot start ffmpeg ({e}); run scripts/setup.sh"),
                )
            })?;
        let stdin = child.stdin.take();
        crate::partial::register(&tmp);
        Ok(Self {
            out,
            tmp,
            child: Some(child),
            stdin,
            frame_bytes: width as usize * height as usize * 3,
            frames: 0,
        })
    }

    /// Appends one RGB frame.
    pub fn push(&mut self, rgb: &[u8]) -> SimResult<()> {
        if rgb.len() != self.frame_bytes {
            return Err(video_err(
                &self.out,
                format!(
                    "frame has {} bytes, expected {}",
                    rgb.len(),
                    self.frame_bytes
                ),
            ));
        }
        let stdin = self
            .stdin
            .as_mut()
            .ok_or_else(|| video_err(&self.out, "writer already finished"))?;
        stdin
            .write_all(rgb)
            .map_err(|e| video_err(&self.out, format!("ffmpeg stopped accepting frames: {e}")))?;
        self.frames += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Closes the stream, waits for ffmpeg, checks the file (ffmpeg exited 0 and printed no
    /// error, and ffprobe finds one video stream with as many packets as frames were pushed) and
    /// moves it into place. A video of no frames is refused.
    pub fn finish(mut self) -> SimResult<PathBuf> {
        drop(self.stdin.take());
        let child = self
            .child
            .take()
            .ok_or_else(|| video_err(&self.out, "writer already finished"))?;
        let output = child
            .wait_with_output()
            .map_err(|e| video_err(&self.out, format!("waiting for ffmpeg: {e}")))?;
        let result = if self.frames == 0 {
            Err(video_err(
                &self.out,
                "no frames were rendered; a video needs at least one (raise --seconds)",
            ))
        } else if !output.status.success() || !output.stderr.is_empty() {
            // With `-loglevel error`, anything ffmpeg prints is an error (a full disk, ...).
            Err(video_err(
                &self.out,
                format!(
                    "ffmpeg failed ({}): {}",
                    output.status,
                    String::from_utf8_lossy(&output.stderr).trim()
                ),
            ))
        } else {
            verify(&self.tmp, self.frames).map_err(|m| video_err(&self.out, m))
        };
        let moved = result.and_then(|_| {
            std::fs::rename(&self.tmp, &self.out)
                .map_err(|e| video_err(&self.out, format!("rename: {e}")))
        });
        if moved.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        crate::partial::unregister(&self.tmp);
        moved.map(|_| self.out.clone())
    }
}

/// Writes one `width x height` RGB image to `out` as a PNG (through ffmpeg, into a temporary
/// file renamed into place, so a failed write leaves nothing at `out`).
pub fn write_png(out: &Path, width: u32, height: u32, rgb: &[u8]) -> SimResult<()> {
    check_writable(out)?;
    if width == 0 || height == 0 || rgb.len() != width as usize * height as usize * 3 {
        return Err(video_err(
            out,
            format!("{} bytes for a {width}x{height} RGB image", rgb.len()),
        ));
    }
    let tmp = crate::partial::partial_path(out, ".png");
    crate::partial::register(&tmp);
    let run = || -> Result<(), String> {
        let mut child = Command::new("ffmpeg")
            .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo"])
            .args([
                "-pix_fmt",
                "rgb24",
                "-s",
                &format!("{width}x{height}"),
                "-i",
                "-",
            ])
            .args(["-frames:v", "1", "-f", "image2", "-c:v", "png"])
            .arg(&tmp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot start ffmpeg ({e}); run scripts/setup.sh"))?;
        let mut stdin = child.stdin.take().ok_or("ffmpeg has no stdin")?;
        stdin
            .write_all(rgb)
            .map_err(|e| format!("ffmpeg stopped accepting the image: {e}"))?;
        drop(stdin);
        let o = child
            .wait_with_output()
            .map_err(|e| format!("waiting for ffmpeg: {e}"))?;
        if !o.status.success() || !o.stderr.is_empty() {
            return Err(format!(
                "ffmpeg failed ({}): {}",
                o.status,
                String::from_utf8_lossy(&o.stderr).trim()
            ));
        }
        std::fs::rename(&tmp, out).map_err(|e| format!("rename: {e}"))
    };
    let r = run();
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    crate::partial::unregister(&tmp);
    r.map_err(|m| video_err(out, m))
}

/// ffprobe counts the video packets of `path`: they must be `frames`.
fn verify(path: &Path, frames: usize) -> Result<(), String> {
    let out = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-select_streams",
            "v:0",
            "-count_packets",
            "-show_entries",
            "stream=nb_read_packets",
            "-of",
            "csv=p=0",
        ])
        .arg(path)
        .output()
        .map_err(|e| {
            format!("cannot run ffprobe to check the video ({e}); run scripts/setup.sh")
        })?;
    let text = String::from_utf8_lossy(&out.stdout);
    let n: Option<usize> = text.trim().parse().ok();
    if !out.status.success() || n != Some(frames) {
        return Err(format!(
            "the written video does not play back: ffprobe found {} of {frames} frames{}",
            n.map_or("none".to_string(), |n| n.to_string()),
            match String::from_utf8_lossy(&out.stderr).trim() {
                "" => String::new(),
                e => format!(" ({e})"),
            }
        ));
    }
    Ok(())
}

impl Drop for VideoWriter {
    fn drop(&mut self) {
        // An unfinished writer leaves nothing behind.
        drop(self.stdin.take());
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_file(&self.tmp);
            crate::partial::unregister(&self.tmp);
        }
    }
}
