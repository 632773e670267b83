//! H.264 MP4 writing through Debian's `ffmpeg` (installed by `scripts/setup.sh`).
//!
//! Contract: [`VideoWriter::create`] checks that the output folder is writable before any frame is
//! produced; frames go to a temporary file beside the output, which [`VideoWriter::finish`] renames
//! into place only when ffmpeg succeeded, so no half-written video is ever left at the output path.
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

impl VideoWriter {
    /// Starts an encoder for `width x height` frames at `fps`.
    pub fn create(out: impl AsRef<Path>, width: u32, height: u32, fps: u32) -> SimResult<Self> {
        let out = out.as_ref().to_path_buf();
        check_writable(&out)?;
        if !width.is_multiple_of(2) || !height.is_multiple_of(2) {
            return Err(video_err(
                &out,
                format!("H.264 needs even sizes, got {width}x{height}"),
            ));
        }
        if fps == 0 {
            return Err(video_err(&out, "fps must be positive"));
        }
        let name = out
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = out.with_file_name(format!(".{name}.partial.mp4"));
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
            .args([
                "-c:v",
                "libx264",
                "-preset",
                "veryfast",
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
            ])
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

    /// Closes the stream, waits for ffmpeg and moves the file into place.
    pub fn finish(mut self) -> SimResult<PathBuf> {
        drop(self.stdin.take());
        let child = self
            .child
            .take()
            .ok_or_else(|| video_err(&self.out, "writer already finished"))?;
        let output = child
            .wait_with_output()
            .map_err(|e| video_err(&self.out, format!("waiting for ffmpeg: {e}")))?;
        if !output.status.success() {
            let _ = std::fs::remove_file(&self.tmp);
            return Err(video_err(
                &self.out,
                format!(
                    "ffmpeg failed: {}",
                    String::from_utf8_lossy(&output.stderr).trim()
                ),
            ));
        }
        std::fs::rename(&self.tmp, &self.out)
            .map_err(|e| video_err(&self.out, format!("rename: {e}")))?;
        Ok(self.out.clone())
    }
}

impl Drop for VideoWriter {
    fn drop(&mut self) {
        // An unfinished writer leaves nothing behind.
        drop(self.stdin.take());
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
