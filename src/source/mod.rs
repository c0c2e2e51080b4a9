//! Frame sources at the edge: an image file, a folder of frames, an MJPEG stream over HTTP (as
//! phone IP-camera apps serve it), a USB webcam (V4L2, behind the `webcam` feature), and a
//! grabber thread that keeps the newest frame for the app and the robot loop.
//!
//! A source is named by one string: a file path, a folder path (optionally `@FPS`), an
//! `http://` URL, or `webcam:N` (optionally `webcam:N@WxH`, and `/mjpg` or `/yuyv` to force the
//! pixel format).

pub mod grabber;
pub mod mjpeg;
#[cfg(feature = "webcam")]
pub mod webcam;
pub mod yuyv;

pub use grabber::{FrameGrabber, GrabbedFrames, SourceEvent};

use image::RgbImage;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use thiserror::Error;

/// Why a source gave no frame.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum SourceError {
    /// The spec does not parse.
    #[error("bad source `{0}`: expected a file, a folder, an http(s):// URL or webcam:N")]
    BadSpec(String),
    /// No such file or folder.
    #[error("no such file or folder: {0}")]
    NotFound(String),
    /// A frame that does not decode.
    #[error("cannot decode {what}: {why}")]
    Decode {
        /// Which frame.
        what: String,
        /// The decoder's words.
        why: String,
    },
    /// A folder without images.
    #[error("no images (.png, .jpg, .jpeg, .bmp) in {0}")]
    EmptyFolder(String),
    /// The network failed (after the retries).
    #[error("stream {url}: {why}")]
    Network {
        /// The URL.
        url: String,
        /// What went wrong.
        why: String,
    },
    /// The source has no more frames.
    #[error("end of the frames")]
    End,
    /// No camera at that index.
    #[error("no camera found at /dev/video{0}")]
    NoCamera(u32),
    /// The camera exists but this build cannot drive it.
    #[error("{0}")]
    Camera(String),
    /// A live source sent no new frame for this many milliseconds.
    #[error("no new frame for {0} ms")]
    Stalled(u64),
}

/// Pixel formats the webcam source decodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WebcamFormat {
    /// Motion JPEG (what UVC webcams send at 720p and above at 30 fps).
    Mjpeg,
    /// Uncompressed YUYV 4:2:2.
    Yuyv,
}

/// A parsed source name.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceSpec {
    /// One image, returned again on every call.
    File(PathBuf),
    /// The images of a folder in name order, at `fps` frames per second (as fast as asked when
    /// None).
    Folder {
        /// The folder.
        path: PathBuf,
        /// Pace.
        fps: Option<f64>,
    },
    /// An MJPEG (or single-JPEG) URL.
    Http(String),
    /// `/dev/videoN`, optionally at a resolution and in a format.
    Webcam {
        /// N.
        index: u32,
        /// Requested size.
        size: Option<(u32, u32)>,
        /// Requested pixel format (`MJPG` or `YUYV`; both tried, MJPEG first, when None).
        format: Option<WebcamFormat>,
    },
}

impl SourceSpec {
    /// Parse a source name.
    ///
    /// # Errors
    /// A malformed name, or a path that does not exist.
    pub fn parse(s: &str) -> Result<Self, SourceError> {
        let bad = || SourceError::BadSpec(s.to_string());
        if s.starts_with("http://") || s.starts_with("https://") {
            return Ok(Self::Http(s.to_string()));
        }
        if let Some(rest) = s.strip_prefix("webcam:") {
            let (rest, format) = match rest.split_once('/') {
                Some((r, f)) => match f.to_ascii_lowercase().as_str() {
                    "mjpg" | "mjpeg" => (r, Some(WebcamFormat::Mjpeg)),
                    "yuyv" => (r, Some(WebcamFormat::Yuyv)),
                    _ => return Err(bad()),
                },
                None => (rest, None),
            };
            let (n, size) = match rest.split_once('@') {
                Some((n, wh)) => {
                    let (w, h) = wh.split_once('x').ok_or_else(bad)?;
                    let w: u32 = w.parse().map_err(|_| bad())?;
                    let h: u32 = h.parse().map_err(|_| bad())?;
                    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
                        return Err(bad());
                    }
                    (n, Some((w, h)))
                }
                None => (rest, None),
            };
            let index: u32 = n.parse().map_err(|_| bad())?;
            return Ok(Self::Webcam {
                index,
                size,
                format,
            });
        }
        let (path, fps) = match s.rsplit_once('@') {
            Some((p, f)) if Path::new(p).is_dir() => {
                let fps: f64 = f.parse().map_err(|_| bad())?;
                if !(fps > 0.0 && fps <= 1000.0) {
                    return Err(bad());
                }
                (p, Some(fps))
            }
            _ => (s, None),
        };
        let p = PathBuf::from(path);
        if p.is_dir() {
            Ok(Self::Folder { path: p, fps })
        } else if p.is_file() {
            Ok(Self::File(p))
        } else {
            Err(SourceError::NotFound(path.to_string()))
        }
    }
}

/// Something that yields frames. Calls block until the next frame (or an error).
pub trait FrameSource: Send {
    /// The next frame.
    ///
    /// # Errors
    /// The source's failure; [`SourceError::End`] when a folder ran out.
    fn next_frame(&mut self) -> Result<RgbImage, SourceError>;
    /// What it is, for the status bar.
    fn describe(&self) -> String;
    /// The name of the frame last returned, when it has one (a file's name).
    fn frame_name(&self) -> Option<String> {
        None
    }
}

/// Open a source.
///
/// # Errors
/// Files that do not exist or decode, empty folders, URLs that do not connect, missing cameras.
pub fn open(spec: &SourceSpec) -> Result<Box<dyn FrameSource>, SourceError> {
    Ok(match spec {
        SourceSpec::File(p) => Box::new(FileSource::open(p)?),
        SourceSpec::Folder { path, fps } => Box::new(FolderSource::open(path, *fps)?),
        SourceSpec::Http(url) => Box::new(mjpeg::MjpegSource::connect(url)?),
        SourceSpec::Webcam {
            index,
            size,
            format,
        } => open_webcam(*index, *size, *format)?,
    })
}

fn open_webcam(
    index: u32,
    size: Option<(u32, u32)>,
    format: Option<WebcamFormat>,
) -> Result<Box<dyn FrameSource>, SourceError> {
    if !Path::new(&format!("/dev/video{index}")).exists() {
        return Err(SourceError::NoCamera(index));
    }
    #[cfg(feature = "webcam")]
    {
        Ok(Box::new(webcam::Webcam::open(index, size, format)?))
    }
    #[cfg(not(feature = "webcam"))]
    {
        let _ = (size, format);
        Err(SourceError::Camera(format!(
            "/dev/video{index} exists, but this build has no webcam support (build with --features webcam)"
        )))
    }
}

/// Decode an image file to RGB.
///
/// # Errors
/// Missing or undecodable files.
pub fn load_rgb(path: &Path) -> Result<RgbImage, SourceError> {
    let bytes =
        std::fs::read(path).map_err(|_| SourceError::NotFound(path.display().to_string()))?;
    image::load_from_memory(&bytes)
        .map(|i| i.to_rgb8())
        .map_err(|e| SourceError::Decode {
            what: path.display().to_string(),
            why: e.to_string(),
        })
}

/// One image file.
#[derive(Debug)]
pub struct FileSource {
    path: PathBuf,
    image: RgbImage,
}

impl FileSource {
    /// Load it.
    ///
    /// # Errors
    /// Missing or undecodable.
    pub fn open(path: &Path) -> Result<Self, SourceError> {
        Ok(Self {
            image: load_rgb(path)?,
            path: path.to_path_buf(),
        })
    }
}

impl FrameSource for FileSource {
    fn next_frame(&mut self) -> Result<RgbImage, SourceError> {
        Ok(self.image.clone())
    }
    fn describe(&self) -> String {
        self.path.display().to_string()
    }
}

/// The images of a folder in name order.
#[derive(Debug)]
pub struct FolderSource {
    path: PathBuf,
    files: Vec<PathBuf>,
    next: usize,
    period: Option<Duration>,
    due: Option<Instant>,
}

impl FolderSource {
    /// List the folder's images (.png, .jpg, .jpeg, .bmp; sorted by file name).
    ///
    /// # Errors
    /// A missing or empty folder.
    pub fn open(path: &Path, fps: Option<f64>) -> Result<Self, SourceError> {
        let rd = std::fs::read_dir(path)
            .map_err(|_| SourceError::NotFound(path.display().to_string()))?;
        let mut files: Vec<PathBuf> = rd
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| {
                p.is_file()
                    && p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                        matches!(
                            e.to_ascii_lowercase().as_str(),
                            "png" | "jpg" | "jpeg" | "bmp"
                        )
                    })
            })
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(SourceError::EmptyFolder(path.display().to_string()));
        }
        Ok(Self {
            path: path.to_path_buf(),
            files,
            next: 0,
            period: fps.map(|f| Duration::from_secs_f64(1.0 / f)),
            due: None,
        })
    }

    /// The files, in the order they are played.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }
}

impl FrameSource for FolderSource {
    fn next_frame(&mut self) -> Result<RgbImage, SourceError> {
        let Some(p) = self.files.get(self.next) else {
            return Err(SourceError::End);
        };
        if let (Some(_), Some(due)) = (self.period, self.due) {
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
        }
        self.due = self.period.map(|p| Instant::now() + p);
        self.next += 1;
        load_rgb(p)
    }
    fn frame_name(&self) -> Option<String> {
        let p = self.files.get(self.next.checked_sub(1)?)?;
        Some(p.file_name()?.to_string_lossy().to_string())
    }
    fn describe(&self) -> String {
        format!(
            "{} ({}/{} frames)",
            self.path.display(),
            self.next,
            self.files.len()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_specs() {
        assert_eq!(
            SourceSpec::parse("http://10.0.0.2:8080/video").unwrap(),
            SourceSpec::Http("http://10.0.0.2:8080/video".into())
        );
        assert_eq!(
            SourceSpec::parse("https://me:pw@cam.local/feed").unwrap(),
            SourceSpec::Http("https://me:pw@cam.local/feed".into())
        );
        assert_eq!(
            SourceSpec::parse("webcam:0").unwrap(),
            SourceSpec::Webcam {
                index: 0,
                size: None,
                format: None
            }
        );
        assert_eq!(
            SourceSpec::parse("webcam:1@1280x720/yuyv").unwrap(),
            SourceSpec::Webcam {
                index: 1,
                size: Some((1280, 720)),
                format: Some(WebcamFormat::Yuyv)
            }
        );
        for bad in ["webcam:x", "webcam:0@12", "webcam:0@1x1", "webcam:0/h264"] {
            assert!(
                matches!(SourceSpec::parse(bad), Err(SourceError::BadSpec(_))),
                "{bad}"
            );
        }
        assert!(matches!(
            SourceSpec::parse("/no/such/thing.png"),
            Err(SourceError::NotFound(_))
        ));
        let dir = std::env::temp_dir();
        let spec = format!("{}@15", dir.display());
        assert_eq!(
            SourceSpec::parse(&spec).unwrap(),
            SourceSpec::Folder {
                path: dir.clone(),
                fps: Some(15.0)
            }
        );
    }

    #[test]
    fn missing_camera_is_named() {
        let e = open(&SourceSpec::Webcam {
            index: 57,
            size: None,
            format: None,
        })
        .err()
        .unwrap();
        assert_eq!(e, SourceError::NoCamera(57));
        assert_eq!(e.to_string(), "no camera found at /dev/video57");
    }
}
