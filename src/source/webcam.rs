//! USB webcams through V4L2 (the `v4l` crate; needs libclang at build time for its bindings, so it
//! sits behind the `webcam` feature). Asks for MJPEG at the requested size (most UVC webcams,
//! the paper's C930e among them, deliver 1280×720 at 30 fps only as MJPEG) and falls back to YUYV.

use super::yuyv::yuyv_to_rgb;
use super::{FrameSource, SourceError, WebcamFormat};
use image::RgbImage;
use v4l::buffer::Type;
use v4l::io::mmap::Stream;
use v4l::io::traits::CaptureStream;
use v4l::video::Capture;
use v4l::{Device, FourCC};

/// An open webcam streaming through memory-mapped buffers.
pub struct Webcam {
    index: u32,
    stream: Stream<'static>,
    width: u32,
    height: u32,
    fourcc: FourCC,
    // Keep the device open while the stream runs.
    _device: Device,
}

impl Webcam {
    /// Open `/dev/videoN`, optionally at `size` and in `format` (MJPEG, then YUYV, when None).
    ///
    /// # Errors
    /// No such camera, or one that does not stream a format we decode.
    pub fn open(
        index: u32,
        size: Option<(u32, u32)>,
        format: Option<WebcamFormat>,
    ) -> Result<Self, SourceError> {
        let cam = |why: String| SourceError::Camera(format!("/dev/video{index}: {why}"));
        let dev = Device::new(index as usize).map_err(|_| SourceError::NoCamera(index))?;
        let mut fmt = dev.format().map_err(|e| cam(e.to_string()))?;
        if let Some((w, h)) = size {
            fmt.width = w;
            fmt.height = h;
        }
        let mut chosen = None;
        let wanted: Vec<FourCC> = match format {
            Some(WebcamFormat::Mjpeg) => vec![FourCC::new(b"MJPG")],
            Some(WebcamFormat::Yuyv) => vec![FourCC::new(b"YUYV")],
            None => vec![FourCC::new(b"MJPG"), FourCC::new(b"YUYV")],
        };
        for fourcc in wanted {
            fmt.fourcc = fourcc;
            if let Ok(f) = dev.set_format(&fmt) {
                if f.fourcc == fourcc {
                    chosen = Some(f);
                    break;
                }
            }
        }
        let f =
            chosen.ok_or_else(|| cam("does not stream the asked format (MJPEG or YUYV)".into()))?;
        let mut stream =
            Stream::with_buffers(&dev, Type::VideoCapture, 4).map_err(|e| cam(e.to_string()))?;
        stream.set_timeout(std::time::Duration::from_secs(2));
        Ok(Self {
            index,
            stream,
            width: f.width,
            height: f.height,
            fourcc: f.fourcc,
            _device: dev,
        })
    }
}

impl FrameSource for Webcam {
    fn next_frame(&mut self) -> Result<RgbImage, SourceError> {
        let (buf, meta) = self
            .stream
            .next()
            .map_err(|e| SourceError::Camera(format!("/dev/video{}: {e}", self.index)))?;
        let bytes = &buf[..(meta.bytesused as usize).min(buf.len())];
        if self.fourcc == FourCC::new(b"MJPG") {
            image::load_from_memory_with_format(bytes, image::ImageFormat::Jpeg)
                .map(|i| i.to_rgb8())
                .map_err(|e| SourceError::Decode {
                    what: format!("a frame of /dev/video{}", self.index),
                    why: e.to_string(),
                })
        } else {
            yuyv_to_rgb(bytes, self.width, self.height).ok_or_else(|| SourceError::Decode {
                what: format!("a frame of /dev/video{}", self.index),
                why: "short YUYV buffer".into(),
            })
        }
    }

    fn describe(&self) -> String {
        format!(
            "/dev/video{} {}x{} {}",
            self.index, self.width, self.height, self.fourcc
        )
    }
}
