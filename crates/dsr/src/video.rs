//! Writers of frame sequences, for animations: a numbered PNG sequence
//! (`frames/%04d.png`), an animated GIF, or an MP4 encoded by `ffmpeg`.
//!
//! * A PNG sequence writes each frame as it comes, atomically (a temporary
//!   file renamed into place, [`crate::output::write_atomic`]): a stopped
//!   animation leaves the frames it finished and no partial one. Frame `k`
//!   is the pattern with its one `%d` / `%0Nd` replaced by `k` (from 0).
//! * A GIF (8-bit palette per frame, NeuQuant quantisation, looping) and an
//!   MP4 (H.264, yuv420p, by an `ffmpeg` executable the caller names, fed
//!   raw RGB frames on its standard input) are written to a temporary file
//!   beside the output and renamed into place by [`FrameWriter::finish`]: a
//!   writer dropped before that leaves nothing.
//!
//! Sizes: a GIF is at most 65535 pixels on a side; an MP4 of odd width or
//! height is padded by one black column or row (yuv420p needs even sizes).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use crate::image::Image;
use crate::{Error, Result};

/// What an animation's output path asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VideoFormat {
    /// `frames/%04d.png`: one PNG per frame.
    PngSequence,
    /// `out.gif`.
    Gif,
    /// `out.mp4` (through ffmpeg).
    Mp4,
}

/// The message of an output path that is none of the three.
const EXPECTED: &str = "expected a PNG sequence pattern (frames/%04d.png), a .gif or an .mp4";

impl VideoFormat {
    /// The format `path` asks for: a `.png` name with one `%d` or `%0Nd`,
    /// `.gif` or `.mp4` (any case).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the path and what is expected.
    pub fn of(path: &Path) -> Result<VideoFormat> {
        let name = path.to_string_lossy();
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "png" if pattern_parts(&name).is_some() => Ok(VideoFormat::PngSequence),
            "png" => Err(Error::invalid(format!(
                "{}: a PNG sequence needs one %d or %04d in the name for the frame number ({EXPECTED})",
                path.display()
            ))),
            "gif" => Ok(VideoFormat::Gif),
            "mp4" => Ok(VideoFormat::Mp4),
            _ => Err(Error::invalid(format!("{}: {EXPECTED}", path.display()))),
        }
    }
}

/// `(before, zero-padded width, after)` of a name with exactly one `%d` /
/// `%0Nd` (and no other `%`).
fn pattern_parts(name: &str) -> Option<(&str, usize, &str)> {
    if name.matches('%').count() != 1 {
        return None;
    }
    let (before, rest) = name.split_once('%')?;
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    let after = rest[digits..].strip_prefix('d')?;
    let width = if digits == 0 { 0 } else { rest[..digits].parse().ok()? };
    (width <= 12).then_some((before, width, after))
}

/// Frame `k`'s file of the PNG sequence `pattern` (`frames/%04d.png`, frame
/// 7: `frames/0007.png`).
///
/// # Errors
/// [`Error::InvalidInput`] if `pattern` has no single `%d` / `%0Nd`.
pub fn frame_path(pattern: &Path, k: usize) -> Result<PathBuf> {
    let name = pattern.to_string_lossy();
    let (before, width, after) = pattern_parts(&name)
        .ok_or_else(|| Error::invalid(format!("{}: no %d or %04d for the frame number", pattern.display())))?;
    Ok(PathBuf::from(format!("{before}{k:0width$}{after}")))
}

/// Writes the frames of one animation (see the [module docs](self)).
pub struct FrameWriter {
    path: PathBuf,
    width: u32,
    height: u32,
    frames: u64,
    sink: Sink,
}

enum Sink {
    Pngs,
    Gif { encoder: Option<gif::Encoder<std::fs::File>>, temp: tempfile::TempPath, delay_cs: u16 },
    Mp4 { child: Child, temp: tempfile::TempPath, log: tempfile::NamedTempFile, padded: (u32, u32) },
}

/// A temporary file beside `path`, named like the other outputs' (`.dsr-*.tmp`).
fn temp_beside(path: &Path) -> Result<tempfile::NamedTempFile> {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    tempfile::Builder::new().prefix(".dsr-").suffix(".tmp").tempfile_in(folder).map_err(|e| Error::io(path, e))
}

impl FrameWriter {
    /// A writer of `width` × `height` frames at `fps` to `path` (format by
    /// [`VideoFormat::of`]); `ffmpeg` is the executable for an MP4.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a path of no known format, an fps that is
    /// not positive and finite, a GIF over 65535 pixels on a side, an MP4
    /// without `ffmpeg` (the message says what to install); [`Error::Io`]
    /// if the temporary file cannot be made or ffmpeg cannot be started.
    pub fn create(path: &Path, width: u32, height: u32, fps: f64, ffmpeg: Option<&Path>) -> Result<FrameWriter> {
        if !(fps > 0.0 && fps.is_finite()) {
            return Err(Error::invalid(format!("fps = {fps} must be positive and finite")));
        }
        let sink = match VideoFormat::of(path)? {
            VideoFormat::PngSequence => Sink::Pngs,
            VideoFormat::Gif => {
                let (w, h) = (u16::try_from(width), u16::try_from(height));
                let (Ok(w), Ok(h)) = (w, h) else {
                    return Err(Error::invalid(format!(
                        "{}: a GIF is at most 65535 pixels on a side, not {width}x{height}",
                        path.display()
                    )));
                };
                let (file, temp) = temp_beside(path)?.into_parts();
                let mut encoder = gif::Encoder::new(file, w, h, &[]).map_err(|e| gif_error(path, e))?;
                encoder.set_repeat(gif::Repeat::Infinite).map_err(|e| gif_error(path, e))?;
                // GIF delays are in hundredths of a second
                let delay_cs = (100.0 / fps).round().clamp(1.0, f64::from(u16::MAX)) as u16;
                Sink::Gif { encoder: Some(encoder), temp, delay_cs }
            }
            VideoFormat::Mp4 => {
                let Some(ffmpeg) = ffmpeg else {
                    return Err(Error::invalid(format!("{}: {NO_FFMPEG}", path.display())));
                };
                let temp = temp_beside(path)?.into_temp_path();
                let log = temp_beside(path)?;
                let padded = (width + width % 2, height + height % 2);
                let child = Command::new(ffmpeg)
                    .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y", "-f", "rawvideo"])
                    .args(["-pix_fmt", "rgb24", "-s", &format!("{width}x{height}"), "-r", &format!("{fps}")])
                    .args(["-i", "-", "-vf", &format!("pad={}:{}", padded.0, padded.1)])
                    .args(["-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4"])
                    .arg(temp.as_os_str())
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::from(log.reopen().map_err(|e| Error::io(log.path(), e))?))
                    .spawn()
                    .map_err(|e| Error::io(ffmpeg, e))?;
                Sink::Mp4 { child, temp, log, padded }
            }
        };
        Ok(FrameWriter { path: path.to_path_buf(), width, height, frames: 0, sink })
    }

    /// Adds frame `k` (the next one; a PNG sequence names its file by `k`).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an image of another size; [`Error::Io`]
    /// if writing fails (ffmpeg stopped, the disk full).
    pub fn add(&mut self, k: usize, image: &Image) -> Result<()> {
        if (image.width, image.height) != (self.width, self.height) {
            return Err(Error::invalid(format!(
                "frame {k} is {}x{}, the animation {}x{}",
                image.width, image.height, self.width, self.height
            )));
        }
        match &mut self.sink {
            Sink::Pngs => image.write_png(&frame_path(&self.path, k)?)?,
            Sink::Gif { encoder, delay_cs, .. } => {
                let rgb = image.to_srgb8();
                let (w, h) = (self.width as u16, self.height as u16);
                let mut frame = gif::Frame::from_rgb_speed(w, h, &rgb, 10);
                frame.delay = *delay_cs;
                if let Some(e) = encoder {
                    e.write_frame(&frame).map_err(|e| gif_error(&self.path, e))?;
                }
            }
            Sink::Mp4 { child, .. } => {
                let rgb = image.to_srgb8();
                let stdin = child.stdin.as_mut().ok_or_else(|| Error::invalid("ffmpeg's input is closed"))?;
                stdin.write_all(&rgb).map_err(|e| Error::io(&self.path, e))?;
            }
        }
        self.frames += 1;
        Ok(())
    }

    /// Finishes the file and renames it into place (a PNG sequence is
    /// already in place).
    ///
    /// # Errors
    /// [`Error::Io`] if the file cannot be finished or renamed, or ffmpeg
    /// fails (its message is included).
    pub fn finish(mut self) -> Result<()> {
        let path = self.path.clone();
        // what is left for `drop` has nothing to stop
        match std::mem::replace(&mut self.sink, Sink::Pngs) {
            Sink::Pngs => Ok(()),
            Sink::Gif { mut encoder, temp, .. } => {
                // dropping the encoder writes the trailer
                if let Some(e) = encoder.take() {
                    let file = e.into_inner().map_err(|e| Error::io(&path, e))?;
                    file.sync_all().map_err(|e| Error::io(&path, e))?;
                }
                persist(temp, &path)
            }
            Sink::Mp4 { mut child, temp, log, .. } => {
                drop(child.stdin.take());
                let status = child.wait().map_err(|e| Error::io(&path, e))?;
                if !status.success() {
                    let msg = std::fs::read_to_string(log.path()).unwrap_or_default();
                    let msg = msg.lines().last().unwrap_or("no message").to_string();
                    return Err(Error::io(&path, std::io::Error::other(format!("ffmpeg failed ({status}): {msg}"))));
                }
                persist(temp, &path)
            }
        }
    }

    /// The frames added so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// An MP4's encoded size (even; the frames' size padded), else the frames'.
    pub fn encoded_size(&self) -> (u32, u32) {
        match &self.sink {
            Sink::Mp4 { padded, .. } => *padded,
            _ => (self.width, self.height),
        }
    }
}

impl Drop for FrameWriter {
    fn drop(&mut self) {
        // unfinished: stop ffmpeg; the temporary files remove themselves
        if let Sink::Mp4 { child, .. } = &mut self.sink {
            drop(child.stdin.take());
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// The message of an MP4 without ffmpeg.
pub const NO_FFMPEG: &str = "an MP4 needs ffmpeg, which was not found: install it (apt-get install ffmpeg, \
brew install ffmpeg, or pip install imageio-ffmpeg for Python) or set DSR_FFMPEG to its path";

fn persist(temp: tempfile::TempPath, path: &Path) -> Result<()> {
    crate::output::set_readable_path(&temp, path);
    temp.persist(path).map_err(|e| Error::io(path, e.error))
}

fn gif_error(path: &Path, e: gif::EncodingError) -> Error {
    match e {
        gif::EncodingError::Io(e) => Error::io(path, e),
        other => Error::io(path, std::io::Error::other(other.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_paths_name_their_format_and_frames() {
        assert_eq!(VideoFormat::of(Path::new("f/%04d.png")).unwrap(), VideoFormat::PngSequence);
        assert_eq!(VideoFormat::of(Path::new("a.GIF")).unwrap(), VideoFormat::Gif);
        assert_eq!(VideoFormat::of(Path::new("a.mp4")).unwrap(), VideoFormat::Mp4);
        assert!(VideoFormat::of(Path::new("a.png")).unwrap_err().to_string().contains("needs one %d"));
        assert!(VideoFormat::of(Path::new("a.avi")).unwrap_err().to_string().contains("expected a PNG sequence"));
        assert!(VideoFormat::of(Path::new("%d_%d.png")).is_err());
        assert_eq!(frame_path(Path::new("f/%04d.png"), 7).unwrap(), Path::new("f/0007.png"));
        assert_eq!(frame_path(Path::new("f/x%d.png"), 12).unwrap(), Path::new("f/x12.png"));
    }

    #[test]
    fn an_mp4_without_ffmpeg_is_refused_and_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.mp4");
        let e = FrameWriter::create(&p, 8, 8, 12.0, None).err().unwrap().to_string();
        assert!(e.contains("needs ffmpeg") && e.contains("DSR_FFMPEG"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_gif_is_written_only_when_finished() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.gif");
        let img = Image { width: 5, height: 3, pixels: vec![[0.5, 0.2, 0.1]; 15] };
        let mut w = FrameWriter::create(&p, 5, 3, 10.0, None).unwrap();
        w.add(0, &img).unwrap();
        drop(w);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "a dropped writer leaves nothing");
        let mut w = FrameWriter::create(&p, 5, 3, 10.0, None).unwrap();
        for k in 0..3 {
            w.add(k, &img).unwrap();
        }
        w.finish().unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert!(bytes.starts_with(b"GIF89a"));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
